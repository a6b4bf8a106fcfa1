// The one feedback law: u = u_bar + (a k) + K (x - x_bar), the same for the line search's rollouts
// and for executing a solved plan.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

#include "control/ilqr/feedback_policy.h"
#include "control/ilqr/ilqr.h"
#include "toy_systems.h"

namespace baxter::control {
namespace {

TEST(FeedbackPolicy, IsTheAffineLawAroundTheNominal) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  auto random = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = n(rng);
    return M;
  };
  const int N = 5, nx = 4, nu = 2;
  std::vector<Eigen::VectorXd> x_bar(N + 1), u_bar(N), k(N);
  std::vector<Eigen::MatrixXd> K(N);
  for (int t = 0; t < N; ++t) {
    x_bar[t] = random(nx, 1);
    u_bar[t] = random(nu, 1);
    k[t] = random(nu, 1);
    K[t] = random(nu, nx);
  }
  x_bar[N] = random(nx, 1);
  const FeedbackPolicy plain(x_bar, u_bar, K), stepped(x_bar, u_bar, K, k, 0.3);
  EXPECT_EQ(plain.horizon(), N);
  EXPECT_EQ(plain.initial_state(), x_bar[0]);
  Eigen::VectorXd u;
  for (int t = 0; t < N; ++t) {
    plain.control(t, x_bar[t], u);
    EXPECT_EQ(u, u_bar[t]) << "on the nominal, the nominal control";
    const Eigen::VectorXd x = x_bar[t] + random(nx, 1);
    plain.control(t, x, u);
    EXPECT_LT((u - (u_bar[t] + K[t] * (x - x_bar[t]))).norm(), 1e-12);
    stepped.control(t, x, u);
    EXPECT_LT((u - (u_bar[t] + 0.3 * k[t] + K[t] * (x - x_bar[t]))).norm(), 1e-12);
  }
  EXPECT_THROW(FeedbackPolicy(x_bar, u_bar, std::vector<Eigen::MatrixXd>(N - 1)), std::invalid_argument);
  EXPECT_THROW(FeedbackPolicy(std::vector<Eigen::VectorXd>(N + 2), u_bar, K), std::invalid_argument);
  EXPECT_THROW(FeedbackPolicy(x_bar, u_bar, K, std::vector<Eigen::VectorXd>(1), 1.0), std::invalid_argument);
}

TEST(FeedbackPolicy, ExecutingASolvedPlanUnderItReproducesThePlan) {
  // The pendulum's solved swing-up, rolled out under its own gains from its own start: the plan, bit for bit.
  testing::Pendulum dyn;
  const Eigen::VectorXd x0 = Eigen::Vector2d(0, 0);
  const std::vector<Eigen::VectorXd> u0(60, Eigen::VectorXd::Zero(1));
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(2, 2) * 0.1, R = Eigen::MatrixXd::Identity(1, 1) * 0.01;
  testing::QuadraticCost cost(Q, R, 100 * Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(M_PI, 0));
  IlqrSettings s;
  s.max_iterations = 30;
  Ilqr solver(dyn, cost, s);
  const IlqrResult r = solver.solve(x0, u0);
  const FeedbackPolicy policy(r.x, r.u, r.K);
  Trajectory run;
  rollout_closed_loop(dyn, cost, policy, s.max_state_norm, 0, run);
  ASSERT_TRUE(run.ok);
  for (int t = 0; t < 60; ++t) EXPECT_EQ(run.u[t], r.u[t]) << "knot " << t;
  EXPECT_EQ(run.x.back(), r.x.back());
  EXPECT_EQ(run.cost, r.final_cost());
}

}  // namespace
}  // namespace baxter::control
