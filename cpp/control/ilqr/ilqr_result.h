// What the iLQR returns: the nominal trajectory, its feedback gains, and how the solve went.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace baxter::control {

enum class IlqrStatus {
  kConverged,          // cost or gradient tolerance met
  kMaxIterations,      // iteration budget spent; the trajectory is the best accepted one
  kRegularizationMax,  // mu passed mu_max, or the line search failed max_rejected_line_searches times
                       // in a row: no descent found; the best accepted trajectory returns
  kInitialRolloutFailed,  // the initial controls already diverge; x holds the finite prefix only
};

const char* to_string(IlqrStatus status);

struct IlqrDiagnostics {
  int iterations = 0;            // backward passes run (accepted or not)
  int accepted_iterations = 0;   // iterations whose line search accepted a step
  int rejected_rollouts = 0;     // line-search rollouts that diverged (NaN / exploded / failed step)
  int factorization_failures = 0;  // Cholesky failures that raised mu
  std::vector<double> mu;        // mu used at each backward pass
  std::vector<double> step_size;  // accepted line-search step per accepted iteration
  std::vector<double> expected_decrease;  // the quadratic model's decrease for a full step, per backward pass
  int rollouts = 0;              // line-search rollouts run (all iterations)
  int aborted_rollouts = 0;      // of those, stopped early once their cost passed the nominal's
  int linearized_knots = 0;      // knots whose (A, B) came from finite differences (all iterations)
  int interpolated_knots = 0;    // knots whose (A, B) were interpolated (derivative_skip > 1)
  double time_linearize_s = 0;   // finite differences of the dynamics (all knots, all iterations)
  double time_cost_derivatives_s = 0;
  double time_backward_s = 0;
  double time_forward_s = 0;     // rollouts of the line search, including their cost evaluation
  double time_total_s = 0;
  std::vector<std::string> warnings;
};

struct IlqrResult {
  std::vector<Eigen::VectorXd> x;  // N + 1 states; x[0] is the initial state
  std::vector<Eigen::VectorXd> u;  // N controls
  std::vector<Eigen::MatrixXd> K;  // N feedback gains: u_t = u[t] + K[t] (x_t - x[t])
  std::vector<double> cost;        // total cost of the initial rollout and after each accepted step
  // With IlqrSettings::keep_iterates: iterates[i] are the controls whose cost is cost[i].
  std::vector<std::vector<Eigen::VectorXd>> iterates;
  IlqrStatus status = IlqrStatus::kMaxIterations;
  IlqrDiagnostics diagnostics;

  double final_cost() const { return cost.empty() ? 0.0 : cost.back(); }
};

}  // namespace baxter::control
