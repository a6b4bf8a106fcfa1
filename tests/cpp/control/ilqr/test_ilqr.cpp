// Tests of the generic iLQR: exactness on LQR, monotone cost on nonlinear systems, FD accuracy,
// robustness against diverging dynamics, threading.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <stdexcept>

#include "control/ilqr/finite_difference.h"
#include "control/ilqr/ilqr.h"
#include "control/ilqr/thread_pool.h"
#include "toy_systems.h"

namespace baxter::control {
namespace {

using testing::ExplodingIntegrator;
using testing::LinearDynamics;
using testing::Pendulum;
using testing::QuadraticCost;
using testing::TipTargetCost;
using testing::TwoLinkArm;

Eigen::MatrixXd random_matrix(int r, int c, std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0, scale);
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = n(rng);
  return M;
}

TEST(Ilqr, LinearQuadraticEqualsRiccatiInOneIteration) {
  std::mt19937 rng(7);
  const int nx = 4, nu = 2, N = 60;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(nx, nx) + random_matrix(nx, nx, rng, 0.1);
  Eigen::MatrixXd B = random_matrix(nx, nu, rng, 0.5);
  Eigen::MatrixXd L = random_matrix(nx, nx, rng, 1.0);
  Eigen::MatrixXd Q = L * L.transpose() + 0.1 * Eigen::MatrixXd::Identity(nx, nx);
  Eigen::MatrixXd R = 0.3 * Eigen::MatrixXd::Identity(nu, nu);
  Eigen::MatrixXd Qf = 5 * Q;
  LinearDynamics dyn(A, B);
  QuadraticCost cost(Q, R, Qf, Eigen::VectorXd::Zero(nx));
  Eigen::VectorXd x0 = random_matrix(nx, 1, rng, 1.0);

  // Discrete-time Riccati recursion, the reference.
  std::vector<Eigen::MatrixXd> Kref(N);
  Eigen::MatrixXd P = Qf;
  for (int t = N - 1; t >= 0; --t) {
    const Eigen::MatrixXd S = R + B.transpose() * P * B;
    Kref[t] = -S.ldlt().solve(B.transpose() * P * A);
    P = Q + A.transpose() * P * (A + B * Kref[t]);
  }
  std::vector<Eigen::VectorXd> xref(N + 1), uref(N);
  xref[0] = x0;
  for (int t = 0; t < N; ++t) {
    uref[t] = Kref[t] * xref[t];
    xref[t + 1] = A * xref[t] + B * uref[t];
  }

  IlqrSettings s;
  s.mu_initial = 0;
  Ilqr solver(dyn, cost, s);
  IlqrResult r = solver.solve(x0, std::vector<Eigen::VectorXd>(N, Eigen::VectorXd::Zero(nu)));
  EXPECT_EQ(r.status, IlqrStatus::kConverged);
  ASSERT_GE(r.diagnostics.accepted_iterations, 1);
  EXPECT_EQ(r.diagnostics.accepted_iterations, 1) << "one Newton step solves an LQR problem";
  EXPECT_DOUBLE_EQ(r.diagnostics.step_size[0], 1.0);
  for (int t = 0; t < N; ++t) {
    EXPECT_LE((r.u[t] - uref[t]).lpNorm<Eigen::Infinity>(), 1e-8) << "t=" << t;
    EXPECT_LE((r.K[t] - Kref[t]).lpNorm<Eigen::Infinity>(), 1e-8) << "t=" << t;
    EXPECT_LE((r.x[t + 1] - xref[t + 1]).lpNorm<Eigen::Infinity>(), 1e-8) << "t=" << t;
  }
  // The optimal cost is 0.5 x0^T P0 x0.
  EXPECT_NEAR(r.final_cost(), 0.5 * x0.dot(P * x0), 1e-8 * (1 + r.final_cost()));
}

TEST(Ilqr, StabilizeGivesTheRiccatiGainsOfAGivenTrajectoryAndIteratesAreKept) {
  std::mt19937 rng(11);
  const int nx = 3, nu = 1, N = 40;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(nx, nx) + random_matrix(nx, nx, rng, 0.1);
  Eigen::MatrixXd B = random_matrix(nx, nu, rng, 0.5);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(nx, nx), R = Eigen::MatrixXd::Identity(nu, nu);
  LinearDynamics dyn(A, B);
  QuadraticCost cost(Q, R, 3 * Q, Eigen::VectorXd::Zero(nx));
  std::vector<Eigen::MatrixXd> Kref(N);
  Eigen::MatrixXd P = 3 * Q;
  for (int t = N - 1; t >= 0; --t) {
    Kref[t] = -(R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
    P = Q + A.transpose() * P * (A + B * Kref[t]);
  }
  IlqrSettings s;
  s.keep_iterates = true;
  Ilqr solver(dyn, cost, s);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Ones(nx);
  const std::vector<Eigen::VectorXd> u(N, Eigen::VectorXd::Constant(nu, 0.3));
  IlqrResult st = solver.stabilize(x0, u);
  EXPECT_EQ(st.status, IlqrStatus::kConverged);
  for (int t = 0; t < N; ++t) {
    EXPECT_EQ((st.u[t] - u[t]).norm(), 0.0) << "stabilize takes no step";
    EXPECT_LE((st.K[t] - Kref[t]).lpNorm<Eigen::Infinity>(), 1e-4) << "gains at mu = mu_min";
  }
  IlqrResult r = solver.solve(x0, u);
  ASSERT_EQ(r.iterates.size(), r.cost.size());
  EXPECT_EQ((r.iterates.front()[0] - u[0]).norm(), 0.0);
  EXPECT_EQ((r.iterates.back()[5] - r.u[5]).norm(), 0.0);
}

void expect_monotone(const IlqrResult& r) {
  ASSERT_GE(r.cost.size(), 2u);
  for (size_t i = 1; i < r.cost.size(); ++i) {
    EXPECT_LE(r.cost[i], r.cost[i - 1]) << "accepted iteration " << i << " increased the cost";
  }
}

// The pendulum swing-up: from hanging (theta = 0) to upright (pi) and still.
QuadraticCost swing_up_cost() {
  return QuadraticCost(Eigen::Vector2d(0.1, 0.01).asDiagonal(), Eigen::MatrixXd::Constant(1, 1, 0.01),
                       Eigen::Vector2d(100, 10).asDiagonal(), Eigen::Vector2d(M_PI, 0));
}

TEST(Ilqr, PendulumSwingUpCostNeverIncreases) {
  Pendulum dyn;
  const QuadraticCost cost = swing_up_cost();
  IlqrSettings s;
  s.max_iterations = 200;
  Ilqr solver(dyn, cost, s);  // default forward-difference linearization of step()
  IlqrResult r = solver.solve(Eigen::Vector2d(0, 0), std::vector<Eigen::VectorXd>(150, Eigen::VectorXd::Zero(1)));
  expect_monotone(r);
  EXPECT_LT(r.final_cost(), 0.1 * r.cost.front());
  EXPECT_NEAR(r.x.back()[0], M_PI, 0.05) << "the pendulum ends up";
  EXPECT_GT(r.diagnostics.accepted_iterations, 3) << "a swing-up is not a one-step problem";
  EXPECT_EQ(r.diagnostics.mu.size(), static_cast<size_t>(r.diagnostics.iterations));
}

TEST(Ilqr, TwoLinkArmReachCostNeverIncreasesAndReaches) {
  TwoLinkArm dyn;
  TipTargetCost cost(Eigen::Vector2d(0.3, 1.4));
  IlqrSettings s;
  s.max_iterations = 150;
  Ilqr solver(dyn, cost, s);
  Eigen::VectorXd x0(4);
  x0 << 0.2, 0.4, 0, 0;
  IlqrResult r = solver.solve(x0, std::vector<Eigen::VectorXd>(120, Eigen::VectorXd::Zero(2)));
  expect_monotone(r);
  EXPECT_LT((TwoLinkArm::tip(r.x.back()) - Eigen::Vector2d(0.3, 1.4)).norm(), 0.02);
  EXPECT_GT(r.diagnostics.time_linearize_s, 0);
  EXPECT_GT(r.diagnostics.time_backward_s, 0);
  EXPECT_GT(r.diagnostics.time_forward_s, 0);
}

// Derivative skip: on a smooth problem the interpolated (A, B) lead to the same optimum; where the
// dynamics switch (a one-sided spring: a wall), the intervals across the switch are differentiated
// knot by knot, and the result equals the exact solve's.
TEST(Ilqr, DerivativeSkipInterpolatesSmoothStretchesAndDifferentiatesAcrossSwitches) {
  Pendulum dyn;
  const QuadraticCost cost = swing_up_cost();
  IlqrSettings s;
  s.max_iterations = 200;
  const std::vector<Eigen::VectorXd> u0(150, Eigen::VectorXd::Zero(1));
  IlqrResult exact = Ilqr(dyn, cost, s).solve(Eigen::Vector2d(0, 0), u0);
  s.derivative_skip = 3;
  IlqrResult skipped = Ilqr(dyn, cost, s).solve(Eigen::Vector2d(0, 0), u0);
  expect_monotone(skipped);
  EXPECT_EQ(exact.diagnostics.interpolated_knots, 0);
  EXPECT_GT(skipped.diagnostics.interpolated_knots, skipped.diagnostics.linearized_knots)
      << "most knots of a smooth swing-up are interpolated";
  EXPECT_NEAR(skipped.final_cost(), exact.final_cost(), 0.02 * exact.final_cost());
  EXPECT_NEAR(skipped.x.back()[0], M_PI, 0.05);

  // x = (position, velocity) of a unit mass pushed by u into a stiff one-sided wall at position 0.5.
  class Wall : public Dynamics {
   public:
    int state_dim() const override { return 2; }
    int control_dim() const override { return 1; }
    bool step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& x_next, int) const override {
      const double dt = 0.01, pen = std::max(0.0, x[0] - 0.5);
      const double v = x[1] + dt * (u[0] - 2000 * pen - 0.5 * x[1]);
      x_next = Eigen::Vector2d(x[0] + dt * v, v);
      return true;
    }
  } wall;
  // Track 0.6 (past the wall) from t = 40 on: the mass must press into the wall half the horizon.
  QuadraticCost press(Eigen::Vector2d(1, 0.01).asDiagonal(), Eigen::MatrixXd::Constant(1, 1, 1e-4),
                      Eigen::Vector2d(10, 1).asDiagonal(), Eigen::Vector2d(0.6, 0));
  IlqrSettings w;
  w.max_iterations = 100;
  const std::vector<Eigen::VectorXd> uw(80, Eigen::VectorXd::Zero(1));
  IlqrResult wall_exact = Ilqr(wall, press, w).solve(Eigen::Vector2d(0, 0), uw);
  w.derivative_skip = 8;
  IlqrResult wall_skipped = Ilqr(wall, press, w).solve(Eigen::Vector2d(0, 0), uw);
  int anchors = 0;
  for (int t = 0; t < 80; ++t) anchors += (t % 8 == 0 || t == 79);
  const int linearizations = wall_skipped.diagnostics.accepted_iterations + 1;
  EXPECT_GT(wall_skipped.diagnostics.linearized_knots, anchors * linearizations)
      << "the intervals across the wall were differentiated knot by knot";
  EXPECT_GT(wall_skipped.diagnostics.interpolated_knots, 0);
  EXPECT_NEAR(wall_skipped.final_cost(), wall_exact.final_cost(), 0.02 * wall_exact.final_cost());
  EXPECT_GT(wall_skipped.x.back()[0], 0.5) << "it presses into the wall";

  s.derivative_skip = 0;
  EXPECT_THROW(Ilqr(dyn, cost, s), std::invalid_argument);
}

// The thread count never changes the answer: knots are linearized independently and the line
// search's batch is a setting of its own (batches of 1 and of 2 steps).
TEST(Ilqr, OneAndTwoThreadsGiveTheSameSolution) {
  TwoLinkArm dyn;
  TipTargetCost cost(Eigen::Vector2d(-0.5, 1.2));
  Eigen::VectorXd x0 = Eigen::Vector4d(0.1, 0.8, 0, 0);
  std::vector<Eigen::VectorXd> u0(80, Eigen::VectorXd::Zero(2));
  for (int batch : {1, 2}) {
    IlqrSettings s1, s2;
    s1.threads = 1;
    s2.threads = 2;
    s1.line_search_batch = s2.line_search_batch = batch;
    if (batch == 2) s1.line_search_steps = s2.line_search_steps = {1.0, 0.3, 0.1, 0.03};
    Ilqr a(dyn, cost, s1), b(dyn, cost, s2);
    IlqrResult ra = a.solve(x0, u0), rb = b.solve(x0, u0);
    ASSERT_EQ(ra.cost.size(), rb.cost.size());
    for (size_t t = 0; t < ra.u.size(); ++t) EXPECT_EQ((ra.u[t] - rb.u[t]).norm(), 0.0);
    EXPECT_EQ(ra.diagnostics.rollouts, rb.diagnostics.rollouts);
    EXPECT_EQ(ra.diagnostics.rollouts % batch, 0) << "whole batches";
    expect_monotone(ra);
  }
}

// Linear dynamics whose linearization understates B a hundredfold: every step the backward pass
// proposes overshoots a hundred times, so line searches with only large steps fail.
class MisleadingLinearDynamics : public LinearDynamics {
 public:
  using LinearDynamics::LinearDynamics;
  bool linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u, const FiniteDifferenceSettings& fd,
                 Eigen::MatrixXd& A, Eigen::MatrixXd& B, int w) const override {
    LinearDynamics::linearize(x, u, fd, A, B, w);
    B *= 0.01;
    return true;
  }
};

class FlaggedCost : public QuadraticCost {
 public:
  using QuadraticCost::QuadraticCost;
  bool nonnegative() const override { return nonneg; }
  bool nonneg = true;
};

TEST(Ilqr, RolloutsPastTheNominalCostStopEarlyAndStallEndsTheSolve) {
  Eigen::Matrix2d A;  // a double integrator
  A << 1, 0.1, 0, 1;
  const Eigen::MatrixXd B = Eigen::Vector2d(0, 0.1);
  MisleadingLinearDynamics dyn(A, B);
  IlqrSettings s;
  s.max_iterations = 60;
  s.max_rejected_line_searches = 2;
  s.line_search_steps = {1.0, 0.5};
  for (bool nonneg : {true, false}) {
    FlaggedCost cost(Eigen::Matrix2d::Identity(), Eigen::MatrixXd::Constant(1, 1, 1e-6),
                     10 * Eigen::Matrix2d::Identity(), Eigen::Vector2d(1, 0));
    cost.nonneg = nonneg;
    Ilqr solver(dyn, cost, s);
    IlqrResult r = solver.solve(Eigen::Vector2d(0, 0), std::vector<Eigen::VectorXd>(40, Eigen::VectorXd::Zero(1)));
    ASSERT_EQ(r.cost.size(), 1u) << "no step accepted";
    const auto& d = r.diagnostics;
    EXPECT_EQ(r.status, IlqrStatus::kRegularizationMax);
    EXPECT_EQ(d.iterations, 2) << "two failed line searches in a row end it";
    EXPECT_EQ(d.accepted_iterations, 0);
    EXPECT_EQ(d.rollouts, 4);
    ASSERT_FALSE(d.warnings.empty());
    EXPECT_NE(d.warnings.back().find("2 times in a row"), std::string::npos) << d.warnings.back();
    // With a non-negative cost the overshooting candidates stop at the knot where they pass the nominal.
    EXPECT_EQ(d.aborted_rollouts, nonneg ? 4 : 0);
  }
}

TEST(FiniteDifference, PendulumJacobianMatchesAnalytic) {
  Pendulum dyn;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-2, 2);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd x = Eigen::Vector2d(U(rng), U(rng));
    Eigen::VectorXd u = Eigen::VectorXd::Constant(1, U(rng));
    Eigen::MatrixXd Aa, Ba, A, B;
    dyn.analytic(x, Aa, Ba);
    for (auto mode : {FiniteDifferenceMode::kForward, FiniteDifferenceMode::kCentral}) {
      FiniteDifferenceSettings fd;
      fd.mode = mode;
      ASSERT_TRUE(dyn.linearize(x, u, fd, A, B, 0));
      const double tol = mode == FiniteDifferenceMode::kForward ? 1e-6 : 1e-8;
      EXPECT_LE((A - Aa).lpNorm<Eigen::Infinity>(), tol);
      EXPECT_LE((B - Ba).lpNorm<Eigen::Infinity>(), tol);
    }
  }
}

TEST(FiniteDifference, NonFiniteEvaluationIsReportedAndBadEpsilonRejected) {
  const VectorFunction f = [](const Eigen::VectorXd& x, Eigen::VectorXd& out) {
    out = x;
    if (x[0] > 1.0) out[0] = std::nan("");
    return true;
  };
  Eigen::MatrixXd J;
  FiniteDifferenceSettings fd;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 1.0);
  EXPECT_FALSE(finite_difference_jacobian(f, x, x, fd, J));
  fd.epsilon = 0;
  EXPECT_THROW(finite_difference_jacobian(f, x, x, fd, J), std::invalid_argument);
}

TEST(Ilqr, ExplodingDynamicsAreRejectedAsStepsNotCrashes) {
  for (bool report : {true, false}) {
    ExplodingIntegrator dyn(report);
    QuadraticCost cost(Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 1e-3),
                       Eigen::MatrixXd::Constant(1, 1, 100.0), Eigen::VectorXd::Constant(1, 5.0));
    IlqrSettings s;
    s.max_iterations = 50;
    Ilqr solver(dyn, cost, s);
    IlqrResult r = solver.solve(Eigen::VectorXd::Zero(1), std::vector<Eigen::VectorXd>(4, Eigen::VectorXd::Zero(1)));
    EXPECT_GT(r.diagnostics.rejected_rollouts, 0) << "the full step must have diverged and been rejected";
    expect_monotone(r);
    EXPECT_LT(r.final_cost(), r.cost.front());
    for (const auto& x : r.x) EXPECT_TRUE(x.allFinite());
    for (const auto& u : r.u) {
      EXPECT_TRUE(u.allFinite());
      EXPECT_LE(std::abs(u[0]), 1.0) << "every accepted control is inside the stable region";
    }
  }
}

TEST(Ilqr, DivergingInitialGuessReturnsFiniteTrajectoryWithWarning) {
  ExplodingIntegrator dyn(false);
  QuadraticCost cost(Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 1e-3),
                     Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::VectorXd::Zero(1));
  Ilqr solver(dyn, cost);
  IlqrResult r = solver.solve(Eigen::VectorXd::Zero(1), std::vector<Eigen::VectorXd>(5, Eigen::VectorXd::Constant(1, 3.0)));
  EXPECT_EQ(r.status, IlqrStatus::kInitialRolloutFailed);
  EXPECT_FALSE(r.diagnostics.warnings.empty());
  for (const auto& x : r.x) EXPECT_TRUE(x.allFinite());
  for (const auto& u : r.u) EXPECT_TRUE(u.allFinite());
}

TEST(Ilqr, BadInputIsRejectedWithClearErrors) {
  Pendulum dyn;
  QuadraticCost cost(Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1),
                     Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2));
  Ilqr solver(dyn, cost);
  EXPECT_THROW(solver.solve(Eigen::VectorXd::Zero(3), {Eigen::VectorXd::Zero(1)}), std::invalid_argument);
  EXPECT_THROW(solver.solve(Eigen::VectorXd::Zero(2), {}), std::invalid_argument);
  EXPECT_THROW(solver.solve(Eigen::VectorXd::Zero(2), {Eigen::VectorXd::Zero(2)}), std::invalid_argument);
  IlqrSettings bad;
  bad.line_search_steps = {1.5};
  EXPECT_THROW(Ilqr(dyn, cost, bad), std::invalid_argument);
  bad = IlqrSettings{};
  bad.threads = 0;
  EXPECT_THROW(Ilqr(dyn, cost, bad), std::invalid_argument);
}

TEST(ThreadPool, VisitsEveryItemOnceAndRethrows) {
  ThreadPool pool(2);
  for (int rep = 0; rep < 50; ++rep) {
    std::vector<std::atomic<int>> hits(257);
    pool.parallel_for(257, [&](int i, int worker) {
      ASSERT_TRUE(worker == 0 || worker == 1);
      hits[i]++;
    });
    for (auto& h : hits) ASSERT_EQ(h.load(), 1);
  }
  EXPECT_THROW(pool.parallel_for(10, [](int i, int) { if (i == 3) throw std::runtime_error("x"); }),
               std::runtime_error);
  int count = 0;
  ThreadPool single(1);
  single.parallel_for(5, [&](int, int) { ++count; });
  EXPECT_EQ(count, 5);
}

}  // namespace
}  // namespace baxter::control
