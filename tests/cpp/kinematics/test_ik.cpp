// Inverse kinematics: round trips over the phone workspace and from random starts, joint limits,
// unreachable targets.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "kinematics/arm.h"
#include "test_support.h"

using baxter::kinematics::Arm;
using baxter::kinematics::IkOptions;
using baxter::kinematics::IkResult;
using kinematics_test::position_gap;
using kinematics_test::random_q;
using kinematics_test::rotation_gap;

namespace {

// A stylus-down pose over the phone: the phone lies on the table in front of the robot,
// 0.6-0.8 m forward of base, 0.2-0.45 m to its right (scene.xml puts it at y = -0.4), screen at
// table height (z -0.2 .. 0).
Eigen::Matrix4d phone_workspace_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double yaw = (2 * u(rng) - 1) * M_PI;
  const double tilt = 0.15 * u(rng);  // up to ~9 degrees off vertical, in any direction
  const double tilt_dir = 2 * M_PI * u(rng);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_dir), std::sin(tilt_dir), 0)) *
       Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))  // tip's z points down
          .toRotationMatrix();
  T(0, 3) = 0.6 + 0.2 * u(rng);
  T(1, 3) = -0.45 + 0.25 * u(rng);
  T(2, 3) = -0.2 + 0.2 * u(rng);
  return T;
}

Eigen::VectorXd ready_pose() {
  Eigen::VectorXd q(7);
  q << 0.0, -0.6, 0.0, 1.2, 0.0, 1.0, 0.0;  // stylus down over the table
  return q;
}

bool within_limits(const Arm& arm, const Eigen::VectorXd& q) {
  return (q.array() >= arm.lower().array()).all() && (q.array() <= arm.upper().array()).all();
}

IkOptions phone_tolerance(std::uint64_t seed) {
  IkOptions o;
  o.position_tolerance = 1e-4;
  o.rotation_tolerance = 1e-3;
  o.seed = seed;
  return o;
}

}  // namespace

TEST(Ik, RoundTripOverThePhoneWorkspaceFromTheReadyPose) {
  const Arm arm(kinematics_test::project_urdf(), "base", "stylus_tip");
  std::mt19937_64 rng(21);
  const int n = 500;
  int solved = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix4d target = phone_workspace_pose(rng);
    const IkResult r = arm.solve_ik(target, ready_pose(), phone_tolerance(i));
    ASSERT_TRUE(within_limits(arm, r.q)) << r.q.transpose();
    // Checked independently of the solver's own error report.
    if (position_gap(arm.fk(r.q), target) <= 1e-4 && rotation_gap(arm.fk(r.q), target) <= 1e-3) {
      ++solved;
      EXPECT_TRUE(r.converged);
    }
  }
  EXPECT_GE(solved, 0.99 * n) << solved << " of " << n;
}

TEST(Ik, RoundTripOfReachablePosesFromRandomStarts) {
  const Arm arm(kinematics_test::project_urdf(), "base", "right_hand");
  std::mt19937_64 rng(22);
  const int n = 300;
  int solved = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix4d target = arm.fk(random_q(arm, rng));
    const IkResult r = arm.solve_ik(target, random_q(arm, rng), IkOptions());  // 10 um, 0.1 mrad
    ASSERT_TRUE(within_limits(arm, r.q));
    if (r.converged) {
      ++solved;
      EXPECT_LE(position_gap(arm.fk(r.q), target), 1e-5);
      EXPECT_LE(rotation_gap(arm.fk(r.q), target), 1e-4);
    }
  }
  EXPECT_GE(solved, 0.99 * n) << solved << " of " << n;
}

TEST(Ik, StartingAtTheSolutionReturnsItAndIsDeterministic) {
  const Arm arm(kinematics_test::project_urdf(), "base", "stylus_tip");
  const Eigen::Matrix4d target = arm.fk(ready_pose());
  const IkResult at = arm.solve_ik(target, ready_pose());
  EXPECT_TRUE(at.converged);
  EXPECT_EQ(at.iterations, 0);
  EXPECT_EQ((at.q - ready_pose()).norm(), 0.0);
  std::mt19937_64 rng(23);
  const Eigen::Matrix4d other = phone_workspace_pose(rng);
  const IkResult a = arm.solve_ik(other, Eigen::VectorXd::Zero(7), phone_tolerance(5));
  const IkResult b = arm.solve_ik(other, Eigen::VectorXd::Zero(7), phone_tolerance(5));
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(Ik, PositionOnlyIgnoresOrientation) {
  const Arm arm(kinematics_test::project_urdf(), "base", "stylus_tip");
  Eigen::Matrix4d target = Eigen::Matrix4d::Identity();  // an orientation the tip cannot have here
  target.topRightCorner<3, 1>() = Eigen::Vector3d(0.7, -0.3, -0.1);
  IkOptions o;
  o.orientation_weight = 0.0;
  const IkResult r = arm.solve_ik(target, ready_pose(), o);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(position_gap(arm.fk(r.q), target), 1e-5);
}

TEST(Ik, UnreachableTargetFailsClearly) {
  const Arm arm(kinematics_test::project_urdf(), "base", "stylus_tip");
  Eigen::Matrix4d far = arm.fk(ready_pose());
  far(0, 3) = 3.0;
  const IkResult r = arm.solve_ik(far, ready_pose());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 0);  // rejected by the reach bound, no search
  const std::string why = arm.describe_failure(far, r, IkOptions());
  EXPECT_NE(why.find("unreachable"), std::string::npos) << why;
  try {
    arm.ik(far, ready_pose());
    FAIL() << "ik returned for an unreachable target";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("reaches at most"), std::string::npos) << e.what();
  }
  // Within the reach bound but not attainable (behind the robot, inside its torso), with an
  // orientation: searched, then reported with the best errors.
  Eigen::Matrix4d behind = arm.fk(ready_pose());
  behind.topRightCorner<3, 1>() = Eigen::Vector3d(-0.6, 0.3, 0.1);
  IkOptions quick;
  quick.max_restarts = 5;
  const IkResult rb = arm.solve_ik(behind, ready_pose(), quick);
  EXPECT_FALSE(rb.converged);
  EXPECT_GT(rb.position_error, 1e-3);
  const std::string why_b = arm.describe_failure(behind, rb, quick);
  EXPECT_NE(why_b.find("best position error"), std::string::npos) << why_b;
}

TEST(Ik, BadTargetOrStartIsAnInvalidArgument) {
  const Arm arm(kinematics_test::project_urdf());
  Eigen::Matrix4d scaled = Eigen::Matrix4d::Identity() * 2.0;
  EXPECT_THROW(arm.solve_ik(scaled, ready_pose()), std::invalid_argument);
  EXPECT_THROW(arm.solve_ik(Eigen::Matrix4d::Identity(), Eigen::VectorXd::Zero(5)),
               std::invalid_argument);
  IkOptions bad;
  bad.position_tolerance = 0.0;
  EXPECT_THROW(arm.solve_ik(arm.fk(ready_pose()), ready_pose(), bad), std::invalid_argument);
}

TEST(Ik, OneArmSharedByThreadsGivesTheSequentialResults) {
  const Arm arm(kinematics_test::project_urdf(), "base", "stylus_tip");
  std::mt19937_64 rng(24);
  std::vector<Eigen::Matrix4d> targets;
  for (int i = 0; i < 200; ++i) targets.push_back(phone_workspace_pose(rng));
  std::vector<Eigen::VectorXd> sequential;
  for (int i = 0; i < 200; ++i) sequential.push_back(arm.solve_ik(targets[i], ready_pose(), phone_tolerance(i)).q);
  std::vector<std::vector<Eigen::VectorXd>> parallel(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 200; ++i) {
        parallel[t].push_back(arm.solve_ik(targets[i], ready_pose(), phone_tolerance(i)).q);
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) {
    for (int i = 0; i < 200; ++i) EXPECT_EQ(parallel[t][i], sequential[i]) << "thread " << t << " target " << i;
  }
}
