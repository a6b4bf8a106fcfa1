// The iLQR backward pass: a Riccati-like recursion of the quadratic value-function model along the
// nominal trajectory, giving feed-forward steps k_t and feedback gains K_t.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "control/ilqr/cost.h"
#include "control/ilqr/settings.h"

namespace baxter::control {

// Linearization and cost derivatives of the nominal trajectory, knot by knot (N knots + terminal).
struct LinearQuadraticModel {
  std::vector<Eigen::MatrixXd> A, B;          // N each
  std::vector<CostDerivatives> cost;          // N running
  Eigen::VectorXd terminal_lx;
  Eigen::MatrixXd terminal_lxx;
};

struct BackwardPassResult {
  std::vector<Eigen::VectorXd> k;  // N feed-forward steps
  std::vector<Eigen::MatrixXd> K;  // N feedback gains
  // Expected cost change of a step of size a: a * expected_linear + a^2 * expected_quadratic (< 0).
  double expected_linear = 0;
  double expected_quadratic = 0;
  // The knot where the Cholesky of the regularized Quu failed, or -1 if it did not.
  int failed_at = -1;
};

// Runs the recursion with regularization mu. Returns false (and out.failed_at >= 0) when a
// regularized Quu is not positive definite; the caller raises mu and calls again.
bool backward_pass(const LinearQuadraticModel& model, double mu, RegularizationType regularization,
                   BackwardPassResult& out);

}  // namespace baxter::control
