// Placing the phone and the hand camera in the model: set_body_pose (children follow, contacts and
// the screen's frame at once), camera mounts, and the errors for what cannot be placed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "sim/world.h"

namespace baxter::sim {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

Eigen::Matrix4d moved(const Eigen::Matrix4d& pose, const Eigen::Vector3d& shift, double yaw) {
  Eigen::Matrix4d T = pose;
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose.topLeftCorner<3, 3>();
  T.block<3, 1>(0, 3) += shift;
  return T;
}

TEST(Placement, TheScreenFollowsThePhonesNewPose) {
  World w(kScene);
  const Eigen::Matrix4d phone = w.body_pose("phone");
  const Eigen::Matrix4d screen = w.geom_pose("screen");
  const Eigen::Matrix4d relative = phone.inverse() * screen;
  const Eigen::Matrix4d target = moved(phone, Eigen::Vector3d(0.03, -0.02, 0.0), 0.3);
  w.set_body_pose("phone", target);
  EXPECT_LT((w.body_pose("phone") - target).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((w.geom_pose("screen") - target * relative).cwiseAbs().maxCoeff(), 1e-12);
  const ScreenFrame f = w.screen_frame();
  EXPECT_LT((f.center - (target * relative).block<3, 1>(0, 3)).norm(), 0.01);  // the glass' top, 1.5 mm up
  EXPECT_NEAR(std::atan2(f.right.y(), f.right.x()) - std::atan2(screen(1, 0), screen(0, 0)), 0.3, 1e-9);
}

TEST(Placement, RejectsUnknownJointedAndNonRigid) {
  World w(kScene);
  const Eigen::Matrix4d phone = w.body_pose("phone");
  EXPECT_THROW(w.set_body_pose("no_such_body", phone), std::invalid_argument);
  EXPECT_THROW(w.set_body_pose("world", phone), std::invalid_argument);
  EXPECT_THROW(w.set_body_pose("right_upper_shoulder", phone), std::invalid_argument);  // has a joint
  Eigen::Matrix4d scaled = phone;
  scaled.topLeftCorner<3, 3>() *= 1.01;
  EXPECT_THROW(w.set_body_pose("phone", scaled), std::invalid_argument);
  Eigen::Matrix4d mirrored = phone;
  mirrored.col(0) *= -1;
  EXPECT_THROW(w.set_body_pose("phone", mirrored), std::invalid_argument);
  Eigen::Matrix4d nan = phone;
  nan(0, 3) = std::nan("");
  EXPECT_THROW(w.set_body_pose("phone", nan), std::invalid_argument);
  try {
    w.set_body_pose("phone", scaled);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not a rigid transform"), std::string::npos) << e.what();
  }
  EXPECT_LT((w.body_pose("phone") - phone).cwiseAbs().maxCoeff(), 1e-15);  // nothing moved
}

TEST(Placement, CameraMountMovesTheCameraInItsBody) {
  World w(kScene);
  const std::string cam = "right_hand_camera";
  const Eigen::Matrix4d mount = w.camera_mount(cam);
  const Eigen::Matrix4d before = w.camera_pose(cam);
  Eigen::Matrix4d offset = Eigen::Matrix4d::Identity();
  offset.block<3, 1>(0, 3) = Eigen::Vector3d(0.002, 0, 0);
  w.set_camera_mount(cam, mount * offset);
  EXPECT_LT((w.camera_mount(cam) - mount * offset).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((w.camera_pose(cam) - before * offset).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Placement, AmbientLightIsTheHeadlights) {
  World w(kScene);
  EXPECT_NEAR(w.ambient_light().x(), 0.25, 1e-7);
  const auto bright = w.render("phone_top", 32, 24);
  w.set_ambient_light(Eigen::Vector3d::Zero());
  const auto dark = w.render("phone_top", 32, 24);
  long sum_bright = 0, sum_dark = 0;
  for (std::size_t i = 0; i < bright.size(); ++i) sum_bright += bright[i], sum_dark += dark[i];
  EXPECT_LT(sum_dark, sum_bright);
  EXPECT_THROW(w.set_ambient_light(Eigen::Vector3d(-1, 0, 0)), std::invalid_argument);
}

}  // namespace
}  // namespace baxter::sim
