// The cost the iLQR minimises: sum_t l(t, x_t, u_t) + l_N(x_N), with first and (Gauss-Newton) second
// derivatives per knot.
#pragma once

#include <Eigen/Dense>

namespace baxter::control {

// Derivatives of one running-cost term at one knot. Sized by the solver before the call.
struct CostDerivatives {
  Eigen::VectorXd lx, lu;
  Eigen::MatrixXd lxx, luu, lux;  // lux is (control_dim x state_dim)
};

class Cost {
 public:
  virtual ~Cost() = default;

  // As Dynamics::max_workers: how many callers may evaluate at once (worker ids 0..n-1).
  // True if every running and terminal cost is >= 0: then a line-search rollout whose partial sum
  // already exceeds the nominal's total can stop early (it cannot be accepted).
  virtual bool nonnegative() const { return false; }
  virtual int max_workers() const { return 1 << 20; }

  // l(t, x, u) for knot t in [0, N).
  virtual double running(int t, const Eigen::VectorXd& x, const Eigen::VectorXd& u, int worker) const = 0;
  // l_N(x) at the final state.
  virtual double terminal(const Eigen::VectorXd& x, int worker) const = 0;

  // Gradient and Gauss-Newton Hessian of l at knot t (all fields already sized and zeroed).
  virtual void running_derivatives(int t, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                   CostDerivatives& out, int worker) const = 0;
  // Gradient and Hessian of l_N (lx sized state_dim, lxx state_dim^2, zeroed).
  virtual void terminal_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& lx, Eigen::MatrixXd& lxx,
                                    int worker) const = 0;
};

}  // namespace baxter::control
