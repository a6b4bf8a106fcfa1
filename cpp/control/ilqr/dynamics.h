// The discrete-time dynamics the iLQR optimizes over: x' = f(x, u), and its linearization.
#pragma once

#include <Eigen/Dense>

#include "control/ilqr/settings.h"

namespace baxter::control {

class Dynamics {
 public:
  virtual ~Dynamics() = default;

  virtual int state_dim() const = 0;
  virtual int control_dim() const = 0;

  // How many callers may use this object at once, with worker ids 0..max_workers()-1 (each worker
  // owns its own scratch, e.g. an mjData). The solver never runs more threads than this.
  virtual int max_workers() const { return 1 << 20; }

  // One knot: x_next = f(x, u). Returns false when the step failed (non-finite state, simulator
  // instability); the solver then rejects the trajectory that produced it instead of crashing.
  virtual bool step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& x_next,
                    int worker) const = 0;

  // A = df/dx, B = df/du at (x, u). The default differentiates step() numerically per `fd`;
  // a system with analytic or cheaper derivatives overrides it. Returns false on failure.
  virtual bool linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                         const FiniteDifferenceSettings& fd, Eigen::MatrixXd& A, Eigen::MatrixXd& B,
                         int worker) const;
};

}  // namespace baxter::control
