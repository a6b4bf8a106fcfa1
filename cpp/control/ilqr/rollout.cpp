#include "control/ilqr/rollout.h"

#include <cmath>

namespace baxter::control {
namespace {

bool bounded(const Eigen::VectorXd& x, double max_norm) {
  return x.allFinite() && x.lpNorm<Eigen::Infinity>() <= max_norm;
}

// Shared tail of both rollouts: step t with control u, add its cost; false on divergence.
bool advance(const Dynamics& dynamics, const Cost& cost, int t, double max_norm, int worker,
             Trajectory& out) {
  const double l = cost.running(t, out.x[t], out.u[t], worker);
  if (!std::isfinite(l) || !out.u[t].allFinite()) return false;
  out.cost += l;
  if (!dynamics.step(out.x[t], out.u[t], out.x[t + 1], worker)) return false;
  return bounded(out.x[t + 1], max_norm);
}

void finish(const Cost& cost, int N, int worker, Trajectory& out) {
  const double lN = cost.terminal(out.x[N], worker);
  if (!std::isfinite(lN)) {
    out.ok = false;
    out.failed_at = N;
    return;
  }
  out.cost += lN;
  out.ok = true;
}

void fail(int t, int N, Eigen::Index nu, Trajectory& out) {
  out.ok = false;
  out.failed_at = t;
  // Keep the trajectory free of NaNs: hold the last good state, with zero controls, from here on.
  for (int s = t + 1; s <= N; ++s) out.x[s] = out.x[t];
  for (int s = t; s < N; ++s) {
    if (out.u[s].size() != nu || !out.u[s].allFinite()) out.u[s] = Eigen::VectorXd::Zero(nu);
  }
  out.cost = INFINITY;
}

}  // namespace

void rollout_open_loop(const Dynamics& dynamics, const Cost& cost, const Eigen::VectorXd& x0,
                       const std::vector<Eigen::VectorXd>& u, double max_state_norm, int worker,
                       Trajectory& out) {
  const int N = static_cast<int>(u.size());
  out.x.resize(N + 1);
  out.u = u;
  out.x[0] = x0;
  out.cost = 0;
  for (int t = 0; t < N; ++t) {
    out.x[t + 1].resize(x0.size());
    if (!advance(dynamics, cost, t, max_state_norm, worker, out)) return fail(t, N, u[t].size(), out);
  }
  finish(cost, N, worker, out);
}

void rollout_closed_loop(const Dynamics& dynamics, const Cost& cost, const FeedbackPolicy& policy,
                         double max_state_norm, int worker, Trajectory& out, double abort_above) {
  const int N = policy.horizon();
  out.x.resize(N + 1);
  out.u.resize(N);
  out.x[0] = policy.initial_state();
  out.cost = 0;
  out.aborted = false;
  const bool may_abort = std::isfinite(abort_above) && cost.nonnegative();
  const Eigen::Index nu = dynamics.control_dim();
  for (int t = 0; t < N; ++t) {
    policy.control(t, out.x[t], out.u[t]);
    out.x[t + 1].resize(out.x[0].size());
    if (!advance(dynamics, cost, t, max_state_norm, worker, out)) return fail(t, N, nu, out);
    if (may_abort && out.cost > abort_above) {
      fail(t + 1, N, nu, out);
      out.aborted = true;
      return;
    }
  }
  finish(cost, N, worker, out);
}

}  // namespace baxter::control
