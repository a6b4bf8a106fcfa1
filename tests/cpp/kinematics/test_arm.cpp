// Arm: FK against the published figures and Rethink's URDF, frames, limits, and error messages.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>

#include "kinematics/arm.h"
#include "test_support.h"

using baxter::kinematics::Arm;
using kinematics_test::position_gap;
using kinematics_test::random_q;
using kinematics_test::rotation_gap;

namespace {

using kinematics_test::contains;
using kinematics_test::message_of;

Eigen::VectorXd vec7(double a, double b, double c, double d, double e, double f, double g) {
  Eigen::VectorXd q(7);
  q << a, b, c, d, e, f, g;
  return q;
}

}  // namespace

TEST(Arm, RightHandAtPinocchiosReferencePositions) {
  const Arm arm(kinematics_test::project_urdf());
  const Eigen::Matrix4d zero = arm.fk(Eigen::VectorXd::Zero(7));
  EXPECT_NEAR(zero(0, 3), 0.797461795, 1e-9);
  EXPECT_NEAR(zero(1, 3), -0.992464634, 1e-9);
  EXPECT_NEAR(zero(2, 3), 0.320976000, 1e-9);
  const Eigen::Matrix4d bent = arm.fk(vec7(0.3, -0.5, 0.2, 1.0, -0.1, 0.8, 0.4));
  EXPECT_NEAR(bent(0, 3), 0.823231113, 1e-9);
  EXPECT_NEAR(bent(1, 3), -0.541266892, 1e-9);
  EXPECT_NEAR(bent(2, 3), 0.113193115, 1e-9);
}

TEST(Arm, JointNamesLimitsAndDampingAreRethinks) {
  const Arm arm(kinematics_test::project_urdf());
  const std::vector<std::string> names{"right_s0", "right_s1", "right_e0", "right_e1",
                                       "right_w0", "right_w1", "right_w2"};
  EXPECT_EQ(arm.joint_names(), names);
  const double lower[7] = {-1.70167993878, -2.147, -3.05417993878, -0.05, -3.059, -1.57079632679, -3.059};
  const double upper[7] = {1.70167993878, 1.047, 3.05417993878, 2.618, 3.059, 2.094, 3.059};
  for (int i = 0; i < 7; ++i) {
    EXPECT_DOUBLE_EQ(arm.lower()[i], lower[i]) << names[i];
    EXPECT_DOUBLE_EQ(arm.upper()[i], upper[i]) << names[i];
    EXPECT_DOUBLE_EQ(arm.damping()[i], 0.7) << names[i];
  }
  EXPECT_DOUBLE_EQ(arm.effort_limits()[1], 100.0);
  EXPECT_DOUBLE_EQ(arm.velocity_limits()[6], 4.0);
}

TEST(Arm, AgreesWithRethinksUrdfAtRandomConfigurations) {
  if (!kinematics_test::have_reference()) {
    GTEST_SKIP() << "reference URDF absent: " << kinematics_test::reference_urdf();
  }
  for (const std::string frame : {"right_hand", "right_hand_camera", "right_gripper"}) {
    const Arm ours(kinematics_test::project_urdf(), "base", frame);
    const Arm theirs(kinematics_test::reference_urdf(), "base", frame);
    ASSERT_EQ(ours.joint_names(), theirs.joint_names());
    std::mt19937_64 rng(11);
    double worst_p = 0, worst_r = 0;
    for (int s = 0; s < 1000; ++s) {
      const Eigen::VectorXd q = random_q(ours, rng);
      worst_p = std::max(worst_p, position_gap(ours.fk(q), theirs.fk(q)));
      worst_r = std::max(worst_r, rotation_gap(ours.fk(q), theirs.fk(q)));
    }
    EXPECT_LE(worst_p, 1e-6) << frame;
    EXPECT_LE(worst_r, 1e-6) << frame;
  }
}

TEST(Arm, AnyFrameByNameAgreesWithAnArmEndingThere) {
  const Arm to_hand(kinematics_test::project_urdf(), "base", "right_hand");
  const Arm to_tip(kinematics_test::project_urdf(), "base", "stylus_tip");
  std::mt19937_64 rng(12);
  for (int s = 0; s < 100; ++s) {
    const Eigen::VectorXd q = random_q(to_hand, rng);
    EXPECT_LT(position_gap(to_hand.fk_frame(q, "stylus_tip"), to_tip.fk(q)), 1e-12);
    EXPECT_LT(rotation_gap(to_hand.fk_frame(q, "stylus_tip"), to_tip.fk(q)), 1e-12);
    EXPECT_LT(position_gap(to_tip.fk_frame(q, "right_hand"), to_hand.fk(q)), 1e-12);
  }
  // Frames the arm does not move are constant: the torso is the base here.
  EXPECT_LT((to_hand.fk_frame(Eigen::VectorXd::Ones(7), "torso") - Eigen::Matrix4d::Identity())
                .norm(),
            1e-15);
}

TEST(Arm, StylusTipIsEightCentimetresAlongTheGrippersZ) {
  const Arm arm(kinematics_test::project_urdf());
  const Eigen::VectorXd q = vec7(0.1, -0.4, 0.3, 1.1, -0.2, 0.9, 0.5);
  const Eigen::Matrix4d gripper = arm.fk_frame(q, "right_gripper");
  const Eigen::Matrix4d tip = arm.fk_frame(q, "stylus_tip");
  const Eigen::Vector3d along = tip.topRightCorner<3, 1>() - gripper.topRightCorner<3, 1>();
  EXPECT_NEAR(along.norm(), 0.08, 1e-12);
  EXPECT_NEAR(along.normalized().dot(gripper.block<3, 1>(0, 2)), 1.0, 1e-12);
  EXPECT_LT(rotation_gap(tip, gripper), 1e-12);
}

TEST(Arm, UnknownFrameListsTheFramesThereAre) {
  const Arm arm(kinematics_test::project_urdf());
  const std::string msg = message_of([&] { arm.fk_frame(Eigen::VectorXd::Zero(7), "left_hand"); });
  EXPECT_TRUE(contains(msg, "unknown frame 'left_hand'")) << msg;
  EXPECT_TRUE(contains(msg, "stylus_tip")) << msg;
  EXPECT_TRUE(contains(msg, "right_hand_camera")) << msg;
  EXPECT_TRUE(contains(msg, "base")) << msg;
  const std::string tip = message_of([] { Arm(kinematics_test::project_urdf(), "base", "hand"); });
  EXPECT_TRUE(contains(tip, "no link 'hand'")) << tip;
  EXPECT_TRUE(contains(tip, "right_gripper")) << tip;
}

TEST(Arm, FrameMovedByJointsOutsideTheChainSaysWhich) {
  if (!kinematics_test::have_reference()) {
    GTEST_SKIP() << "reference URDF absent: " << kinematics_test::reference_urdf();
  }
  const Arm arm(kinematics_test::reference_urdf());
  const std::string msg = message_of([&] { arm.fk_frame(Eigen::VectorXd::Zero(7), "head"); });
  EXPECT_TRUE(contains(msg, "head_pan")) << msg;
  EXPECT_TRUE(contains(msg, "right_hand")) << msg;
}

TEST(Arm, TipNotBelowBaseIsRefused) {
  const std::string msg =
      message_of([] { Arm(kinematics_test::project_urdf(), "right_hand", "base"); });
  EXPECT_TRUE(contains(msg, "not below base 'right_hand'")) << msg;
}

TEST(Arm, WrongJointVectorLengthSaysTheExpectedLength) {
  const Arm arm(kinematics_test::project_urdf());
  const std::string msg = message_of([&] { arm.fk(Eigen::VectorXd::Zero(6)); });
  EXPECT_TRUE(contains(msg, "has 6 entries, expected 7")) << msg;
  EXPECT_TRUE(contains(msg, "right_s0")) << msg;
  EXPECT_THROW(arm.jacobian(Eigen::VectorXd::Zero(8)), std::invalid_argument);
  EXPECT_THROW(arm.fk_frame(Eigen::VectorXd::Zero(3), "stylus_tip"), std::invalid_argument);
  Eigen::VectorXd nan = Eigen::VectorXd::Zero(7);
  nan[3] = NAN;
  const std::string bad = message_of([&] { arm.fk(nan); });
  EXPECT_TRUE(contains(bad, "right_e1")) << bad;
  EXPECT_TRUE(contains(bad, "not finite")) << bad;
}
