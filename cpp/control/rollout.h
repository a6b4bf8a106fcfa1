// Forward simulation of a control sequence (open loop, or closed loop around a nominal with the
// backward pass's k and K), with its cost. A rollout that diverges is reported, never propagated.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "control/cost.h"
#include "control/dynamics.h"

namespace baxter::control {

struct Trajectory {
  std::vector<Eigen::VectorXd> x;  // N + 1
  std::vector<Eigen::VectorXd> u;  // N
  double cost = 0;
  bool ok = false;   // every step succeeded, every state and cost term is finite and bounded
  int failed_at = -1;  // the knot whose step failed, if !ok
  bool aborted = false;  // stopped early because its cost passed abort_above (not a divergence)
};

// x = rollout of u from x0. `max_state_norm` bounds |x|_inf (explosion counts as failure).
void rollout_open_loop(const Dynamics& dynamics, const Cost& cost, const Eigen::VectorXd& x0,
                       const std::vector<Eigen::VectorXd>& u, double max_state_norm, int worker,
                       Trajectory& out);

// u_t = u_nom_t + step * k_t + K_t (x_t - x_nom_t): the iLQR forward pass for one line-search step.
// With a non-negative cost, a rollout whose partial cost passes abort_above stops there (!ok,
// aborted, cost = INFINITY): the line search could not accept it anyway.
void rollout_closed_loop(const Dynamics& dynamics, const Cost& cost, const Trajectory& nominal,
                         const std::vector<Eigen::VectorXd>& k, const std::vector<Eigen::MatrixXd>& K,
                         double step, double max_state_norm, int worker, Trajectory& out,
                         double abort_above = INFINITY);

}  // namespace baxter::control
