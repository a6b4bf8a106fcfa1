#include "control/ilqr/dynamics.h"

#include "control/ilqr/finite_difference.h"

namespace baxter::control {

bool Dynamics::linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                         const FiniteDifferenceSettings& fd, Eigen::MatrixXd& A, Eigen::MatrixXd& B,
                         int worker) const {
  Eigen::VectorXd fx(state_dim());
  if (!step(x, u, fx, worker) || !fx.allFinite()) return false;
  const VectorFunction of_x = [&](const Eigen::VectorXd& xp, Eigen::VectorXd& out) {
    return step(xp, u, out, worker);
  };
  const VectorFunction of_u = [&](const Eigen::VectorXd& up, Eigen::VectorXd& out) {
    return step(x, up, out, worker);
  };
  return finite_difference_jacobian(of_x, x, fx, fd, A) &&
         finite_difference_jacobian(of_u, u, fx, fd, B);
}

}  // namespace baxter::control
