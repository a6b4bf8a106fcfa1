#include "control/ilqr/ilqr.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace baxter::control {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

const char* to_string(IlqrStatus status) {
  switch (status) {
    case IlqrStatus::kConverged: return "converged";
    case IlqrStatus::kMaxIterations: return "max_iterations";
    case IlqrStatus::kRegularizationMax: return "regularization_max";
    case IlqrStatus::kInitialRolloutFailed: return "initial_rollout_failed";
  }
  return "unknown";
}

Ilqr::Ilqr(const Dynamics& dynamics, const Cost& cost, IlqrSettings settings)
    : dynamics_(dynamics), cost_(cost), settings_(std::move(settings)) {
  const auto& s = settings_;
  if (s.max_iterations < 0) throw std::invalid_argument("IlqrSettings.max_iterations must be >= 0");
  if (s.threads < 1) throw std::invalid_argument("IlqrSettings.threads must be >= 1");
  if (s.mu_initial < 0 || s.mu_min < 0 || !(s.mu_max > s.mu_min) || !(s.mu_factor > 1)) {
    throw std::invalid_argument(
        "IlqrSettings: need mu_initial >= 0, mu_min >= 0, mu_max > mu_min, mu_factor > 1");
  }
  if (s.max_rejected_line_searches < 0) {
    throw std::invalid_argument("IlqrSettings.max_rejected_line_searches must be >= 0");
  }
  if (s.line_search_batch < 1) throw std::invalid_argument("IlqrSettings.line_search_batch must be >= 1");
  if (s.line_search_steps.empty()) throw std::invalid_argument("IlqrSettings.line_search_steps is empty");
  for (double a : s.line_search_steps) {
    if (!(a > 0 && a <= 1)) throw std::invalid_argument("IlqrSettings.line_search_steps must be in (0, 1]");
  }
  if (s.derivative_skip < 1) throw std::invalid_argument("IlqrSettings.derivative_skip must be >= 1");
  if (!(s.derivative_interpolation_tolerance >= 0)) {
    throw std::invalid_argument("IlqrSettings.derivative_interpolation_tolerance must be >= 0");
  }
  if (!(s.finite_difference.epsilon > 0)) {
    throw std::invalid_argument("IlqrSettings.finite_difference.epsilon must be > 0");
  }
  const int workers = std::max(1, std::min({s.threads, dynamics.max_workers(), cost.max_workers()}));
  pool_ = std::make_unique<ThreadPool>(workers);
}

void Ilqr::increase_mu() {
  delta_ = std::max(settings_.mu_factor, delta_ * settings_.mu_factor);
  mu_ = std::max(settings_.mu_min, mu_ * delta_);
}

void Ilqr::decrease_mu() {
  delta_ = std::min(1.0 / settings_.mu_factor, delta_ / settings_.mu_factor);
  mu_ = mu_ * delta_ > settings_.mu_min ? mu_ * delta_ : 0.0;
}

namespace {

// max over A and B of |X_b - X_a|_F / mean(|X_a|_F, |X_b|_F): how much the dynamics changed over an interval.
double relative_change(const Eigen::MatrixXd& Aa, const Eigen::MatrixXd& Ab, const Eigen::MatrixXd& Ba,
                       const Eigen::MatrixXd& Bb) {
  auto rel = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    const double scale = 0.5 * (x.norm() + y.norm());
    return scale > 0 ? (y - x).norm() / scale : 0.0;
  };
  return std::max(rel(Aa, Ab), rel(Ba, Bb));
}

}  // namespace

bool Ilqr::linearize(const Trajectory& nominal, IlqrDiagnostics& diag) {
  const int N = static_cast<int>(nominal.u.size());
  const int nx = dynamics_.state_dim(), nu = dynamics_.control_dim();
  const int skip = std::max(1, settings_.derivative_skip);
  auto anchor = [skip, N](int t) { return t % skip == 0 || t == N - 1; };  // differentiated in pass 1
  model_.A.resize(N);
  model_.B.resize(N);
  model_.cost.resize(N);
  std::atomic<bool> ok{true};
  std::vector<double> fd_time(pool_->size(), 0.0), cost_time(pool_->size(), 0.0);
  auto differentiate = [&](int t, int worker) {
    const auto t0 = Clock::now();
    if (!dynamics_.linearize(nominal.x[t], nominal.u[t], settings_.finite_difference, model_.A[t],
                             model_.B[t], worker) ||
        !model_.A[t].allFinite() || !model_.B[t].allFinite()) {
      ok = false;
    }
    fd_time[worker] += seconds_since(t0);
  };
  const auto start = Clock::now();
  // Pass 1: the cost derivatives of every knot, the dynamics' at the anchor knots (every skip-th and
  // the last).
  pool_->parallel_for(N + 1, [&](int t, int worker) {
    if (t == N) {  // the terminal cost's derivatives ride along as one more item
      const auto c0 = Clock::now();
      model_.terminal_lx = Eigen::VectorXd::Zero(nx);
      model_.terminal_lxx = Eigen::MatrixXd::Zero(nx, nx);
      cost_.terminal_derivatives(nominal.x[N], model_.terminal_lx, model_.terminal_lxx, worker);
      cost_time[worker] += seconds_since(c0);
      return;
    }
    if (anchor(t)) differentiate(t, worker);
    const auto t1 = Clock::now();
    CostDerivatives& d = model_.cost[t];
    d.lx = Eigen::VectorXd::Zero(nx);
    d.lu = Eigen::VectorXd::Zero(nu);
    d.lxx = Eigen::MatrixXd::Zero(nx, nx);
    d.luu = Eigen::MatrixXd::Zero(nu, nu);
    d.lux = Eigen::MatrixXd::Zero(nu, nx);
    cost_.running_derivatives(t, nominal.x[t], nominal.u[t], d, worker);
    cost_time[worker] += seconds_since(t1);
  });
  int anchors = 0;
  for (int t = 0; t < N; ++t) anchors += anchor(t);
  int differentiated = anchors;
  if (skip > 1 && ok) {
    // Pass 2: the interior knots of the intervals whose ends differ too much are differentiated;
    // the rest are interpolated.
    std::vector<int> exact;
    std::vector<char> interpolate(N, 0);
    for (int a = 0; a < N - 1; a += skip) {
      const int b = std::min(a + skip, N - 1);
      if (b - a < 2) continue;
      const bool smooth = relative_change(model_.A[a], model_.A[b], model_.B[a], model_.B[b]) <=
                          settings_.derivative_interpolation_tolerance;
      for (int t = a + 1; t < b; ++t) {
        if (smooth) {
          interpolate[t] = 1;
        } else {
          exact.push_back(t);
        }
      }
    }
    pool_->parallel_for(static_cast<int>(exact.size()), [&](int i, int worker) { differentiate(exact[i], worker); });
    differentiated += static_cast<int>(exact.size());
    for (int t = 0; t < N; ++t) {
      if (!interpolate[t]) continue;
      const int a = t - t % skip, b = std::min(a + skip, N - 1);
      const double w = static_cast<double>(t - a) / (b - a);
      model_.A[t] = (1 - w) * model_.A[a] + w * model_.A[b];
      model_.B[t] = (1 - w) * model_.B[a] + w * model_.B[b];
    }
  }
  diag.linearized_knots += differentiated;
  diag.interpolated_knots += N - differentiated;
  // Wall time, split between the two phases in proportion to the CPU time each took.
  const double wall = seconds_since(start);
  double fd = 0, cc = 0;
  for (size_t w = 0; w < fd_time.size(); ++w) {
    fd += fd_time[w];
    cc += cost_time[w];
  }
  const double share = (fd + cc) > 0 ? fd / (fd + cc) : 1.0;
  diag.time_linearize_s += wall * share;
  diag.time_cost_derivatives_s += wall * (1 - share);
  bool derivatives_finite = model_.terminal_lx.allFinite() && model_.terminal_lxx.allFinite();
  for (const auto& d : model_.cost) {
    derivatives_finite = derivatives_finite && d.lx.allFinite() && d.lu.allFinite() &&
                         d.lxx.allFinite() && d.luu.allFinite() && d.lux.allFinite();
  }
  return ok && derivatives_finite;
}

IlqrResult Ilqr::solve(const Eigen::VectorXd& x0, const std::vector<Eigen::VectorXd>& u_initial) {
  const auto solve_start = Clock::now();
  const int nx = dynamics_.state_dim(), nu = dynamics_.control_dim();
  if (x0.size() != nx) {
    throw std::invalid_argument("Ilqr::solve: x0 has " + std::to_string(x0.size()) +
                                " entries, the dynamics' state has " + std::to_string(nx));
  }
  if (!x0.allFinite()) throw std::invalid_argument("Ilqr::solve: x0 is not finite");
  if (u_initial.empty()) throw std::invalid_argument("Ilqr::solve: empty control sequence (N = 0)");
  for (size_t t = 0; t < u_initial.size(); ++t) {
    if (u_initial[t].size() != nu || !u_initial[t].allFinite()) {
      throw std::invalid_argument("Ilqr::solve: u_initial[" + std::to_string(t) +
                                  "] is not a finite vector of size " + std::to_string(nu));
    }
  }
  const int N = static_cast<int>(u_initial.size());
  const auto& s = settings_;

  IlqrResult result;
  IlqrDiagnostics& diag = result.diagnostics;
  mu_ = s.mu_initial;
  delta_ = 1;

  Trajectory nominal;
  {
    const auto t0 = Clock::now();
    rollout_open_loop(dynamics_, cost_, x0, u_initial, s.max_state_norm, 0, nominal);
    diag.time_forward_s += seconds_since(t0);
  }
  // Every exit goes through here: the best (= current nominal) trajectory, and gains for it (zero
  // gains when no backward pass succeeded).
  auto finish = [&](IlqrStatus status) {
    result.status = status;
    result.x = nominal.x;
    result.u = nominal.u;
    if (static_cast<int>(result.K.size()) != N) result.K.assign(N, Eigen::MatrixXd::Zero(nu, nx));
    diag.time_total_s = seconds_since(solve_start);
    return result;
  };
  if (!nominal.ok) {
    diag.warnings.push_back("initial rollout diverged at knot " + std::to_string(nominal.failed_at) +
                            "; returning it unoptimized (states held after the failure)");
    return finish(IlqrStatus::kInitialRolloutFailed);
  }
  result.cost.push_back(nominal.cost);
  if (s.keep_iterates) result.iterates.push_back(nominal.u);

  const int batch = s.line_search_batch;
  std::vector<Trajectory> candidates(batch);
  BackwardPassResult bp;
  bool need_linearization = true;
  double last_relative_improvement = INFINITY;
  int rejected_in_a_row = 0;
  for (int iter = 0; iter < s.max_iterations; ++iter) {
    if (need_linearization) {
      if (!linearize(nominal, diag)) {
        diag.warnings.push_back("linearization produced non-finite derivatives at iteration " +
                                std::to_string(iter) + "; returning the best trajectory so far");
        return finish(IlqrStatus::kRegularizationMax);
      }
      need_linearization = false;
    }
    // Backward pass; a failed factorization raises mu and retries.
    {
      const auto t0 = Clock::now();
      bool ok = false;
      while (!(ok = backward_pass(model_, mu_, s.regularization, bp))) {
        ++diag.factorization_failures;
        increase_mu();
        if (mu_ > s.mu_max) break;
      }
      diag.time_backward_s += seconds_since(t0);
      ++diag.iterations;
      diag.mu.push_back(mu_);
      if (!ok) {
        diag.warnings.push_back("Quu not positive definite up to mu_max; returning the best trajectory");
        return finish(IlqrStatus::kRegularizationMax);
      }
    }
    result.K = bp.K;  // gains of the current nominal (overwritten only by a pass around a new nominal)

    // Convergence: a tiny feed-forward step or a tiny last improvement.
    double gradient = 0;
    for (int t = 0; t < N; ++t) {
      gradient += (bp.k[t].array().abs() / (nominal.u[t].array().abs() + 1.0)).maxCoeff();
    }
    gradient /= N;
    diag.expected_decrease.push_back(-(bp.expected_linear + bp.expected_quadratic));
    if ((gradient < s.gradient_tolerance && mu_ < 1e-5) || last_relative_improvement < s.cost_tolerance) {
      return finish(IlqrStatus::kConverged);
    }

    // Line search: batches of line_search_batch step sizes roll out in parallel; of a batch's acceptable
    // steps the cheapest wins, and later batches (smaller steps) run only if none was acceptable.
    const auto t0 = Clock::now();
    int accepted = -1;
    double accepted_step = 0;
    for (size_t first = 0; first < s.line_search_steps.size() && accepted < 0; first += batch) {
      const int count = static_cast<int>(std::min<size_t>(batch, s.line_search_steps.size() - first));
      pool_->parallel_for(count, [&](int i, int worker) {
        const FeedbackPolicy policy(nominal.x, nominal.u, bp.K, bp.k, s.line_search_steps[first + i]);
        rollout_closed_loop(dynamics_, cost_, policy, s.max_state_norm, worker, candidates[i], nominal.cost);
      });
      diag.rollouts += count;
      for (int i = 0; i < count; ++i) {
        const double a = s.line_search_steps[first + i];
        if (!candidates[i].ok) {
          ++(candidates[i].aborted ? diag.aborted_rollouts : diag.rejected_rollouts);
          continue;
        }
        const double actual = nominal.cost - candidates[i].cost;
        const double expected = -(a * bp.expected_linear + a * a * bp.expected_quadratic);
        const double ratio = expected > 0 ? actual / expected : (actual > 0 ? 1.0 : -1.0);
        if (ratio > s.min_improvement_ratio && (accepted < 0 || candidates[i].cost < candidates[accepted].cost)) {
          accepted = i;
          accepted_step = a;
        }
      }
    }
    diag.time_forward_s += seconds_since(t0);

    if (accepted >= 0) {
      const double previous = nominal.cost;
      std::swap(nominal, candidates[accepted]);
      result.cost.push_back(nominal.cost);
      if (s.keep_iterates) result.iterates.push_back(nominal.u);
      diag.step_size.push_back(accepted_step);
      ++diag.accepted_iterations;
      last_relative_improvement = (previous - nominal.cost) / std::max(1e-12, std::abs(previous));
      decrease_mu();
      need_linearization = true;
      rejected_in_a_row = 0;
    } else {
      increase_mu();
      if (mu_ > s.mu_max) {
        diag.warnings.push_back("line search found no decrease up to mu_max; returning the best trajectory");
        return finish(IlqrStatus::kRegularizationMax);
      }
      if (++rejected_in_a_row == s.max_rejected_line_searches) {
        diag.warnings.push_back("line search found no decrease " + std::to_string(rejected_in_a_row) +
                                " times in a row; returning the best trajectory");
        return finish(IlqrStatus::kRegularizationMax);
      }
    }
  }
  // Out of iterations. If the last iteration accepted a step, the gains belong to the previous
  // nominal; they are still the best local feedback available without another linearization.
  return finish(IlqrStatus::kMaxIterations);
}

IlqrResult Ilqr::stabilize(const Eigen::VectorXd& x0, const std::vector<Eigen::VectorXd>& u) {
  const auto start = Clock::now();
  const int nx = dynamics_.state_dim(), nu = dynamics_.control_dim();
  if (x0.size() != nx || !x0.allFinite()) throw std::invalid_argument("Ilqr::stabilize: bad x0");
  if (u.empty()) throw std::invalid_argument("Ilqr::stabilize: empty control sequence");
  const int N = static_cast<int>(u.size());
  IlqrResult result;
  IlqrDiagnostics& diag = result.diagnostics;
  Trajectory nominal;
  rollout_open_loop(dynamics_, cost_, x0, u, settings_.max_state_norm, 0, nominal);
  diag.time_forward_s += seconds_since(start);
  result.x = nominal.x;
  result.u = nominal.u;
  result.K.assign(N, Eigen::MatrixXd::Zero(nu, nx));
  result.status = IlqrStatus::kInitialRolloutFailed;
  if (nominal.ok) {
    result.cost.push_back(nominal.cost);
    result.status = IlqrStatus::kRegularizationMax;
    if (linearize(nominal, diag)) {
      BackwardPassResult bp;
      const auto t0 = Clock::now();
      double mu = std::max(settings_.mu_min, settings_.mu_initial);
      bool ok = false;
      while (mu <= settings_.mu_max && !(ok = backward_pass(model_, mu, settings_.regularization, bp))) {
        ++diag.factorization_failures;
        mu *= 10;
      }
      diag.time_backward_s += seconds_since(t0);
      diag.iterations = 1;
      diag.mu.push_back(mu);
      if (ok) {
        result.K = bp.K;
        result.status = IlqrStatus::kConverged;
      }
    }
  }
  diag.time_total_s = seconds_since(start);
  return result;
}

}  // namespace baxter::control
