// Forward simulation of a control sequence (open loop, or closed loop under a FeedbackPolicy), with
// its cost. A rollout that diverges is reported, never propagated.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "control/ilqr/cost.h"
#include "control/ilqr/dynamics.h"
#include "control/ilqr/feedback_policy.h"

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

// x_0 = the policy's initial state, u_t = policy(t, x_t): the iLQR forward pass for one line-search
// step. With a non-negative cost, a rollout whose partial cost passes abort_above stops there (!ok,
// aborted, cost = INFINITY): the line search could not accept it anyway.
void rollout_closed_loop(const Dynamics& dynamics, const Cost& cost, const FeedbackPolicy& policy,
                         double max_state_norm, int worker, Trajectory& out, double abort_above = INFINITY);

}  // namespace baxter::control
