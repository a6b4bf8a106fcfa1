#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <stdexcept>

#include "kinematics/rigid_transform.h"

using baxter::kinematics::check_rigid_transform;
using baxter::kinematics::Pose;
using baxter::kinematics::rotation_about;
using baxter::kinematics::rotation_log;

TEST(RotationLog, RecoversAxisAngleOverTheWholeRange) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  // Small angles, ordinary ones and those near pi, where the naive formula loses digits.
  for (double angle : {1e-9, 1e-5, 0.01, 0.3, 1.0, 2.0, 3.0, 3.1, 3.14159, M_PI - 1e-7}) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      const Eigen::Vector3d w = rotation_log(rotation_about(axis, angle));
      EXPECT_NEAR(w.norm(), angle, 1e-9) << "angle " << angle;
      if (angle < M_PI - 1e-6) {
        EXPECT_LT((w - angle * axis).norm(), 1e-8) << "angle " << angle;
      }
      // Whatever the sign chosen at pi, exp(log R) must give R back.
      EXPECT_LT((rotation_about(w.normalized(), w.norm()) - rotation_about(axis, angle))
                    .cwiseAbs()
                    .maxCoeff(),
                1e-8);
    }
  }
  EXPECT_EQ(rotation_log(Eigen::Matrix3d::Identity()).norm(), 0.0);
}

TEST(Pose, ComposeAndInverse) {
  Pose a;
  a.R = rotation_about(Eigen::Vector3d(1, 2, 3).normalized(), 0.7);
  a.p = Eigen::Vector3d(0.1, -0.2, 0.3);
  const Pose identity = a * a.inverse();
  EXPECT_LT((identity.R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_LT(identity.p.norm(), 1e-15);
  EXPECT_EQ((Pose::from_matrix(a.matrix()).matrix() - a.matrix()).norm(), 0.0);
}

TEST(CheckRigidTransform, RejectsWhatIsNotARigidTransform) {
  EXPECT_NO_THROW(check_rigid_transform(Eigen::Matrix4d::Identity(), "pose"));
  Eigen::Matrix4d scaled = Eigen::Matrix4d::Identity();
  scaled(0, 0) = 2.0;
  try {
    check_rigid_transform(scaled, "IK target pose");
    FAIL() << "a scaled matrix was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("IK target pose"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a rotation"), std::string::npos) << e.what();
  }
  Eigen::Matrix4d bottom = Eigen::Matrix4d::Identity();
  bottom(3, 0) = 1.0;
  EXPECT_THROW(check_rigid_transform(bottom, "pose"), std::invalid_argument);
  Eigen::Matrix4d mirrored = Eigen::Matrix4d::Identity();
  mirrored(2, 2) = -1.0;
  EXPECT_THROW(check_rigid_transform(mirrored, "pose"), std::invalid_argument);
  Eigen::Matrix4d nan = Eigen::Matrix4d::Identity();
  nan(0, 3) = NAN;
  EXPECT_THROW(check_rigid_transform(nan, "pose"), std::invalid_argument);
}
