#include "control/ilqr/finite_difference.h"

#include <stdexcept>

namespace baxter::control {

bool finite_difference_jacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                                const Eigen::VectorXd& fx, const FiniteDifferenceSettings& settings,
                                Eigen::MatrixXd& J) {
  if (!(settings.epsilon > 0.0)) {
    throw std::invalid_argument("finite_difference_jacobian: epsilon must be > 0");
  }
  const Eigen::Index n = x.size();
  const Eigen::Index m = fx.size();
  J.resize(m, n);
  Eigen::VectorXd xp = x;
  Eigen::VectorXd fp(m), fm(m);
  const double eps = settings.epsilon;
  for (Eigen::Index i = 0; i < n; ++i) {
    xp[i] = x[i] + eps;
    if (!f(xp, fp) || !fp.allFinite()) return false;
    if (settings.mode == FiniteDifferenceMode::kCentral) {
      xp[i] = x[i] - eps;
      if (!f(xp, fm) || !fm.allFinite()) return false;
      J.col(i) = (fp - fm) / (2.0 * eps);
    } else {
      J.col(i) = (fp - fx) / eps;
    }
    xp[i] = x[i];
  }
  return true;
}

}  // namespace baxter::control
