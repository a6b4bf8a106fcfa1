#include "kinematics/ik_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace baxter::kinematics {
namespace {

constexpr int kMax = SerialChain::kMaxJoints;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMax, 1>;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMax, kMax>;
using Jac = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMax>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct Evaluation {
  Pose pose;
  Jac J;
  Vec6 error;       // (p_target - p, log(R_target R^T)), base frame
  double cost = 0;  // error^T W error
};

class Problem {
 public:
  Problem(const SerialChain& chain, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
          const Pose& target, const IkOptions& options)
      : chain_(chain), lower_(lower), upper_(upper), target_(target), options_(options) {
    const double w = options.orientation_weight;
    weights_ << 1, 1, 1, w * w, w * w, w * w;
  }

  void evaluate(const Vec& q, Evaluation& e) const {
    e.J.resize(6, chain_.dof());
    chain_.fk_jacobian(q.data(), chain_.dof(), chain_.tip_offset(), e.pose, e.J.data());
    e.error.head<3>() = target_.p - e.pose.p;
    if (options_.orientation_weight > 0.0) {
      e.error.tail<3>() = rotation_log(target_.R * e.pose.R.transpose());
    } else {
      e.error.tail<3>().setZero();
    }
    e.cost = e.error.dot(weights_.cwiseProduct(e.error));
  }

  bool converged(const Evaluation& e) const {
    return e.error.head<3>().norm() <= options_.position_tolerance &&
           e.error.tail<3>().norm() <= options_.rotation_tolerance;
  }

  Vec clamp(const Vec& q) const {
    Vec out = q;
    for (Eigen::Index i = 0; i < q.size(); ++i) out[i] = std::clamp(q[i], lower_[i], upper_[i]);
    return out;
  }

  // One damped Gauss-Newton step from (q, e) with damping lambda; joints at a limit whose step
  // would push them outwards are frozen and the step recomputed without them.
  Vec step(const Vec& q, const Evaluation& e, double lambda) const {
    const int n = chain_.dof();
    Jac J = e.J;
    Vec dq;
    for (int pass = 0; pass < 2; ++pass) {
      const Jac WJ = weights_.asDiagonal() * J;
      Mat H = J.transpose() * WJ;
      H.diagonal().array() += lambda;
      const Vec g = WJ.transpose() * e.error;
      dq = H.llt().solve(g);
      bool froze = false;
      for (int i = 0; i < n; ++i) {
        const bool at_lower = q[i] <= lower_[i] && dq[i] < 0.0;
        const bool at_upper = q[i] >= upper_[i] && dq[i] > 0.0;
        if ((at_lower || at_upper) && J.col(i).squaredNorm() > 0.0) {
          J.col(i).setZero();
          froze = true;
        }
      }
      if (!froze) break;
    }
    return clamp(q + dq);
  }

  const IkOptions& options() const { return options_; }

 private:
  const SerialChain& chain_;
  const Eigen::VectorXd& lower_;
  const Eigen::VectorXd& upper_;
  const Pose& target_;
  const IkOptions& options_;
  Vec6 weights_;
};

}  // namespace

IkResult solve_ik(const SerialChain& chain, const Eigen::VectorXd& lower,
                  const Eigen::VectorXd& upper, const Pose& target, const Eigen::VectorXd& q0,
                  const IkOptions& options) {
  const int n = chain.dof();
  const Problem problem(chain, lower, upper, target, options);
  std::mt19937_64 rng(options.seed);

  IkResult result;
  double best_cost = std::numeric_limits<double>::infinity();
  Evaluation best;
  Vec best_q;

  Evaluation current;
  Evaluation trial;
  Vec q = problem.clamp(Vec(q0));
  for (int attempt = 0; attempt <= options.max_restarts; ++attempt) {
    if (attempt > 0) {
      ++result.restarts;
      for (int i = 0; i < n; ++i) {
        // Continuous joints (infinite limits) restart within one turn.
        const double lo = std::isfinite(lower[i]) ? lower[i] : -M_PI;
        const double hi = std::isfinite(upper[i]) ? upper[i] : M_PI;
        q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
    }
    problem.evaluate(q, current);
    // Sugihara's damping, lambda = mu * (cost + bias): large far away (gradient-like steps), vanishing
    // near a solution (Gauss-Newton's quadratic convergence); mu grows when a step fails.
    double mu = 1.0;
    int stalled = 0;
    for (int it = 0; it < options.max_iterations; ++it) {
      if (problem.converged(current)) break;
      ++result.iterations;
      const Vec q_trial = problem.step(q, current, mu * (current.cost + 1e-6));
      problem.evaluate(q_trial, trial);
      if (trial.cost < current.cost) {
        // A vanishing relative improvement far from the tolerance means a local minimum (often
        // against a joint limit): better to restart than to crawl.
        stalled = (current.cost - trial.cost < 1e-4 * current.cost) ? stalled + 1 : 0;
        q = q_trial;
        std::swap(current, trial);
        mu = std::max(mu * 0.5, 1e-3);
      } else {
        mu *= 8.0;
        ++stalled;
      }
      if (stalled > 8 || mu > 1e8) break;
    }
    // Accepted steps only lower the cost, so an attempt's best is where it ended.
    if (current.cost < best_cost) {
      best_cost = current.cost;
      best = current;
      best_q = q;
    }
    if (problem.converged(best)) break;
  }
  result.q = best_q;
  result.position_error = best.error.head<3>().norm();
  result.rotation_error = rotation_log(target.R * best.pose.R.transpose()).norm();
  result.converged = problem.converged(best);
  return result;
}

}  // namespace baxter::kinematics
