// Our hand-rolled FK and Jacobian against KDL's own solvers and against central differences.
#include <gtest/gtest.h>

#include <random>

#include "kinematics/arm.h"
#include "kinematics/kdl_reference.h"
#include "test_support.h"

using baxter::kinematics::Arm;
using baxter::kinematics::KdlReference;
using baxter::kinematics::rotation_log;
using kinematics_test::position_gap;
using kinematics_test::random_q;
using kinematics_test::rotation_gap;

namespace {

// A chain with every kind of joint the builder supports, axes not along z, and odd origins.
const char* kAwkwardUrdf = R"(<robot name="awkward">
  <link name="root"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <joint name="j1" type="revolute"><parent link="root"/><child link="a"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.7 1.1"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="fixed1" type="fixed"><parent link="a"/><child link="b"/>
    <origin xyz="0 0.25 0" rpy="1.2 0.1 -0.4"/></joint>
  <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz="0.05 0 0.1" rpy="0 1.5707963 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
    <origin xyz="0.2 0.1 0" rpy="-0.5 0 0.2"/><axis xyz="0 0 -1"/></joint>
  <joint name="j4" type="revolute"><parent link="d"/><child link="e"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="1 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";

Eigen::VectorXd random_q_bounded(const Arm& arm, std::mt19937_64& rng) {
  Eigen::VectorXd q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    const double lo = std::isfinite(arm.lower()[i]) ? arm.lower()[i] : -4.0;
    const double hi = std::isfinite(arm.upper()[i]) ? arm.upper()[i] : 4.0;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

void expect_matches_kdl(const Arm& arm, int samples, std::uint64_t seed) {
  KdlReference kdl(arm);
  std::mt19937_64 rng(seed);
  double worst_p = 0, worst_r = 0, worst_j = 0;
  for (int s = 0; s < samples; ++s) {
    const Eigen::VectorXd q = random_q_bounded(arm, rng);
    const Eigen::Matrix4d ours = arm.fk(q);
    const Eigen::Matrix4d theirs = kdl.fk(q);
    worst_p = std::max(worst_p, position_gap(ours, theirs));
    worst_r = std::max(worst_r, rotation_gap(ours, theirs));
    worst_j = std::max(worst_j, (arm.jacobian(q) - kdl.jacobian(q)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_LT(worst_r, 1e-12);
  EXPECT_LT(worst_j, 1e-12);
}

// Central differences of FK: linear velocity from the position, angular from log(R(q+h) R(q-h)^T).
Eigen::MatrixXd numeric_jacobian(const Arm& arm, const Eigen::VectorXd& q, const std::string& frame) {
  const double h = 1e-6;
  Eigen::MatrixXd J(6, arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const Eigen::Matrix4d Tp = arm.fk_frame(qp, frame);
    const Eigen::Matrix4d Tm = arm.fk_frame(qm, frame);
    J.col(i).head<3>() = (Tp.topRightCorner<3, 1>() - Tm.topRightCorner<3, 1>()) / (2 * h);
    const Eigen::Matrix3d Rp = Tp.topLeftCorner<3, 3>();
    const Eigen::Matrix3d Rm = Tm.topLeftCorner<3, 3>();
    J.col(i).tail<3>() = rotation_log(Rp * Rm.transpose()) / (2 * h);
  }
  return J;
}

}  // namespace

TEST(SerialChain, BaxterFkAndJacobianMatchKdlsSolvers) {
  expect_matches_kdl(Arm(kinematics_test::project_urdf(), "base", "right_hand"), 1000, 1);
  expect_matches_kdl(Arm(kinematics_test::project_urdf(), "base", "stylus_tip"), 200, 2);
  expect_matches_kdl(Arm(kinematics_test::project_urdf(), "right_lower_shoulder", "right_wrist"),
                     200, 3);
}

TEST(SerialChain, AnyAxisPrismaticAndContinuousJointsMatchKdl) {
  const Arm arm = Arm::from_urdf_string(kAwkwardUrdf, "awkward.urdf", "root", "e");
  ASSERT_EQ(arm.dof(), 4);
  EXPECT_TRUE(std::isinf(arm.lower()[2]) && std::isinf(arm.upper()[2]));  // continuous j3
  expect_matches_kdl(arm, 500, 4);
}

TEST(SerialChain, JacobianMatchesCentralDifferencesOfFk) {
  const Arm arm(kinematics_test::project_urdf(), "base", "right_hand");
  std::mt19937_64 rng(5);
  double worst = 0;
  for (int s = 0; s < 200; ++s) {
    const Eigen::VectorXd q = random_q(arm, rng);
    for (const std::string frame : {"right_hand", "stylus_tip", "right_hand_camera", "right_wrist"}) {
      const Eigen::MatrixXd analytic = frame == "right_hand" ? arm.jacobian(q)
                                                             : arm.jacobian_frame(q, frame);
      worst = std::max(worst, (analytic - numeric_jacobian(arm, q, frame)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(SerialChain, JacobianOfTheAwkwardChainMatchesCentralDifferences) {
  const Arm arm = Arm::from_urdf_string(kAwkwardUrdf, "awkward.urdf", "root", "e");
  std::mt19937_64 rng(6);
  for (int s = 0; s < 100; ++s) {
    const Eigen::VectorXd q = random_q_bounded(arm, rng);
    EXPECT_LT((arm.jacobian(q) - numeric_jacobian(arm, q, "e")).cwiseAbs().maxCoeff(), 1e-6);
  }
}
