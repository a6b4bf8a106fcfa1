// Iterative LQR (Tassa, Erez, Todorov 2012 "Synthesis and stabilization of complex behaviors through
// online trajectory optimization"), generic over Dynamics and Cost. Knot linearizations and cost
// derivatives run in parallel on a thread pool; line-search rollouts run a batch of step sizes at once.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "control/ilqr/backward_pass.h"
#include "control/ilqr/cost.h"
#include "control/ilqr/dynamics.h"
#include "control/ilqr/ilqr_result.h"
#include "control/ilqr/settings.h"
#include "control/ilqr/rollout.h"
#include "control/ilqr/thread_pool.h"

namespace baxter::control {

class Ilqr {
 public:
  // Keeps references: dynamics and cost must outlive the solver. Throws std::invalid_argument on
  // inconsistent settings.
  Ilqr(const Dynamics& dynamics, const Cost& cost, IlqrSettings settings = {});

  const IlqrSettings& settings() const { return settings_; }
  int threads() const { return pool_->size(); }

  // Minimises the cost from x0, starting from the control sequence u_initial (N = its length).
  // A warm re-solve passes the previous solution's controls (shifted as needed). Never returns NaNs:
  // if no step can be accepted the best trajectory found returns, with a warning in diagnostics.
  IlqrResult solve(const Eigen::VectorXd& x0, const std::vector<Eigen::VectorXd>& u_initial);

  // The nominal trajectory of u from x0 with feedback gains from one linearization and backward
  // pass around it (mu raised until the factorization succeeds); no optimization step is taken.
  // Diagnostics count this one iteration. status is kConverged, or kInitialRolloutFailed /
  // kRegularizationMax (zero gains) when the rollout or the factorization fails.
  IlqrResult stabilize(const Eigen::VectorXd& x0, const std::vector<Eigen::VectorXd>& u);

 private:
  // Fills model_ at the nominal trajectory (parallel over knots); false if a linearization failed.
  bool linearize(const Trajectory& nominal, IlqrDiagnostics& diag);
  void increase_mu();
  void decrease_mu();

  const Dynamics& dynamics_;
  const Cost& cost_;
  IlqrSettings settings_;
  std::unique_ptr<ThreadPool> pool_;
  LinearQuadraticModel model_;
  double mu_ = 0;
  double delta_ = 1;
};

}  // namespace baxter::control
