// The arm's IK on the project's scene: the stylus tip pointing down onto the glass (position + one
// axis), the hand camera's whole pose (position + orientation), joint limits, and unknown frames.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "control/mujoco/arm_ik.h"
#include "sim/world.h"

namespace baxter::control {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

class ArmIkOnScene : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::ifstream(kScene).good()) GTEST_SKIP() << "no " << kScene;
    world = std::make_unique<sim::World>(kScene);
    scratch = mj_makeData(world->model());
  }
  void TearDown() override { mj_deleteData(scratch); }
  std::unique_ptr<sim::World> world;
  mjData* scratch = nullptr;
};

TEST_F(ArmIkOnScene, PutsTheStylusTipOnTheGlassPointingDown) {
  const ArmIk ik(world->model(), "stylus_tip");
  const sim::ScreenFrame screen = world->screen_frame();
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(320, 680), Eigen::Vector2d(40, 400), Eigen::Vector2d(600, 960)}) {
    const Eigen::Vector3d target = screen.pixel_to_world(px.x(), px.y());
    const ArmIkResult r = ik.solve(scratch, target, -screen.normal, sim::viewing_qpos());
    ASSERT_TRUE(r.converged) << px.transpose();
    EXPECT_LT(r.position_error, 1e-5);
    EXPECT_TRUE(((r.q - ik.lower()).array() >= 0).all() && ((ik.upper() - r.q).array() >= 0).all());
    world->set_qpos(r.q);  // the world's own kinematics agree
    const Eigen::Matrix4d T = world->body_pose("stylus_tip");
    EXPECT_LT((T.block<3, 1>(0, 3) - target).norm(), 1e-5);
    EXPECT_LT((T.block<3, 1>(0, 2) + screen.normal).norm(), 1e-4);
    EXPECT_LT((ik.pose(scratch, r.q) - T).norm(), 1e-12);
  }
}

TEST_F(ArmIkOnScene, PosesTheHandCameraWholly) {
  // The viewing pose's camera pose, reached from a seed 0.1 rad off on every joint: position and all
  // three axes (a camera's roll matters: it turns the image).
  world->set_qpos(sim::viewing_qpos());
  const Eigen::Matrix4d view = world->camera_pose("right_hand_camera");
  const ArmIk ik(world->model(), "right_hand_camera", ArmIk::Frame::kCamera);
  const Eigen::VectorXd seed = sim::viewing_qpos().array() + 0.1;
  const ArmIkResult r = ik.solve_pose(scratch, view.block<3, 1>(0, 3), view.block<3, 3>(0, 0), seed);
  ASSERT_TRUE(r.converged) << r.position_error << " " << r.axis_error;
  world->set_qpos(r.q);
  EXPECT_LT((world->camera_pose("right_hand_camera") - view).norm(), 1e-4);
  EXPECT_LT((ik.pose(scratch, r.q) - world->camera_pose("right_hand_camera")).norm(), 1e-12);
  // One axis only (the optical axis, -z) leaves the roll free: the same position, any roll.
  const ArmIk axis_only(world->model(), "right_hand_camera", ArmIk::Frame::kCamera, {}, -Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(axis_only.solve(scratch, view.block<3, 1>(0, 3), -view.block<3, 1>(0, 2), seed).converged);
}

TEST_F(ArmIkOnScene, NamesAnUnknownFrame) {
  try {
    ArmIk(world->model(), "right_hand_camera_x", ArmIk::Frame::kCamera);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no camera 'right_hand_camera_x'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ArmIk(world->model(), "eye"), std::invalid_argument);
  const ArmIk ik(world->model(), "stylus_tip");
  EXPECT_THROW(ik.solve(scratch, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
}

}  // namespace
}  // namespace baxter::control
