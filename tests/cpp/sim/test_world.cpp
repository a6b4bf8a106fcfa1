// The World on the project's scene: loading errors, stepping and state, gravity compensation, MuJoCo
// warnings as MujocoError, rendering and the screen texture, two worlds at once.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "sim/world.h"

namespace baxter::sim {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

TEST(World, LoadsTheScene) {
  World w(kScene);
  EXPECT_EQ(w.nq(), 7);
  EXPECT_EQ(w.nu(), 7);
  EXPECT_DOUBLE_EQ(w.timestep(), 0.002);
  EXPECT_EQ(w.actuator_names().front(), "right_s0");
  EXPECT_EQ(w.screen_width_px(), 640);
  EXPECT_EQ(w.screen_height_px(), 1380);
  // right_hand at q = 0, Rethink's published figures (Pinocchio on baxter.urdf).
  Eigen::Vector3d hand = w.body_pose("right_hand").block<3, 1>(0, 3);
  EXPECT_NEAR((hand - Eigen::Vector3d(0.797461795, -0.992464634, 0.320976000)).norm(), 0, 1e-6);
}

TEST(World, InertialsAndDampingAreTheUrdfs) {
  World w(kScene);
  const mjModel* m = w.model();
  int b = mj_name2id(m, mjOBJ_BODY, "right_upper_shoulder");
  EXPECT_NEAR(m->body_mass[b], 5.70044, 1e-9);
  // URDF tensor of right_upper_shoulder; MuJoCo keeps its principal moments and the COM.
  Eigen::Matrix3d I;
  I << 0.04709102262, 0.00012787556, 0.00614870039, 0.00012787556, 0.03766976455, 0.00078086899, 0.00614870039,
      0.00078086899, 0.03595988478;
  Eigen::Vector3d principal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  Eigen::Vector3d mj(m->body_inertia[3 * b], m->body_inertia[3 * b + 1], m->body_inertia[3 * b + 2]);
  std::sort(mj.data(), mj.data() + 3);
  EXPECT_LT((mj - principal).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(m->body_ipos[3 * b + 2], 0.19127, 1e-12);
  for (int j = 0; j < m->njnt; ++j) EXPECT_DOUBLE_EQ(m->dof_damping[m->jnt_dofadr[j]], 0.7);
  EXPECT_EQ(m->opt.timestep, 0.002);
}

TEST(World, LoadErrorsCarryMuJoCosText) {
  EXPECT_THROW(World("/nonexistent/scene.xml"), std::runtime_error);
  std::string bad = testing::TempDir() + "/bad_scene.xml";
  std::ofstream(bad) << "<mujoco><worldbody><geom type=\"sphere\" size=\"x\"/></worldbody></mujoco>";
  try {
    World w(bad);
    FAIL() << "loaded a broken scene";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_scene.xml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("size"), std::string::npos) << e.what();  // MuJoCo's own words
  }
}

TEST(World, GravityCompensatedServosHoldStill) {
  World w(kScene);
  w.set_qpos(viewing_qpos());
  w.step(500);
  EXPECT_LT((w.state().qpos - viewing_qpos()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(w.time(), 1.0, 1e-9);
}

TEST(World, StateRoundTripsAndReplaysExactly) {
  World w(kScene);
  w.set_qpos(viewing_qpos());
  Eigen::VectorXd target = viewing_qpos().array() + 0.1;
  w.step(target, 20);
  WorldState s = w.state();
  w.step(30);
  Eigen::VectorXd q1 = w.state().qpos;
  w.set_state(s);
  w.step(30);
  EXPECT_EQ((w.state().qpos - q1).cwiseAbs().maxCoeff(), 0.0);  // deterministic
}

TEST(World, WarningsAndDivergenceThrowMujocoError) {
  World w(kScene);
  w.set_qpos(viewing_qpos());
  WorldState s = w.state();
  s.qvel[1] = 1e12;
  w.set_state(s);
  try {
    w.step(1);
    FAIL() << "no error for a huge velocity";
  } catch (const MujocoError& e) {
    EXPECT_NE(std::string(e.what()).find("QVEL"), std::string::npos) << e.what();
  }
  w.set_qpos(viewing_qpos());  // usable again
  EXPECT_NO_THROW(w.step(5));
}

TEST(MujocoErrors, ErrorsInsideMuJoCoBecomeExceptionsNotExits) {
  install_mujoco_handlers();
  try {
    call_guarded("a test", [] { mju_error("boom from inside MuJoCo"); });
    FAIL() << "mju_error returned";
  } catch (const MujocoError& e) {
    EXPECT_EQ(std::string(e.what()), "MuJoCo error in a test: boom from inside MuJoCo");
  }
  // MuJoCo's own compiler swaps in its handler while loading and puts ours back afterwards.
  World w(kScene);
  try {
    call_guarded("a test", [] { mju_error_i("error number %d", 7); });
    FAIL() << "mju_error_i returned";
  } catch (const MujocoError& e) {
    EXPECT_NE(std::string(e.what()).find("error number 7"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(w.step(3));
}

TEST(World, BadInputsAreInvalidArguments) {
  World w(kScene);
  EXPECT_THROW(w.set_ctrl(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  Eigen::VectorXd nan = Eigen::VectorXd::Constant(7, std::numeric_limits<double>::quiet_NaN());
  EXPECT_THROW(w.set_ctrl(nan), std::invalid_argument);
  EXPECT_THROW(w.step(-1), std::invalid_argument);
  EXPECT_THROW(w.body_pose("left_hand"), std::invalid_argument);
  EXPECT_THROW(w.render("right_hand_camera", 0, 10), std::invalid_argument);
  std::vector<std::uint8_t> small(10 * 10 * 3);
  EXPECT_THROW(w.set_screen_texture(small.data(), 10, 10), std::invalid_argument);
}

TEST(World, NonFiniteQposIsRefusedAndTheWorldUnchanged) {
  World w(kScene);
  w.set_qpos(viewing_qpos());
  w.step(3);
  const WorldState before = w.state();
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Eigen::VectorXd q = viewing_qpos();
    q[4] = bad;
    try {
      w.set_qpos(q);
      FAIL() << "expected std::invalid_argument for " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("qpos[4]"), std::string::npos) << e.what();
    }
    const WorldState after = w.state();
    EXPECT_EQ(after.time, before.time);
    EXPECT_EQ(after.qpos, before.qpos);
    EXPECT_EQ(after.qvel, before.qvel);
    EXPECT_EQ(after.ctrl, before.ctrl);
  }
}

TEST(World, InverseDynamicsIsTheActuatorsTorqueWithGravityCompensated) {
  World w(kScene);
  w.set_qpos(viewing_qpos());
  const WorldState before = w.state();
  const Eigen::VectorXd q = viewing_qpos(), zero = Eigen::VectorXd::Zero(7);
  EXPECT_LT(w.inverse_dynamics(q, zero, zero).cwiseAbs().maxCoeff(), 1e-9) << "at rest the compensation holds it";
  for (int i = 0; i < 7; ++i) {
    const Eigen::VectorXd a = Eigen::VectorXd::Unit(7, i);
    const Eigen::VectorXd tau = w.inverse_dynamics(q, zero, a);
    EXPECT_GT(tau[i], 0.0) << "M_ii > 0, joint " << i;
    EXPECT_LT((w.inverse_dynamics(q, zero, 2 * a) - 2 * tau).norm(), 1e-9) << "linear in qacc";
    const double damping = w.model()->dof_damping[i];
    EXPECT_NEAR(w.inverse_dynamics(q, 1e-4 * a, zero)[i], damping * 1e-4, 1e-8) << "the joint damping";
  }
  EXPECT_EQ(w.state().qpos, before.qpos) << "the World's state is untouched";
  EXPECT_EQ(w.state().qvel, before.qvel);
  EXPECT_THROW(w.inverse_dynamics(q, zero, Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST(World, RenderIntoTheCallersBufferIsTheRender) {
  World w(kScene);
  w.set_qpos(viewing_qpos());
  const auto image = w.render("right_hand_camera", 80, 50);
  std::vector<std::uint8_t> out(80 * 50 * 3, 7);
  w.render_into("right_hand_camera", 80, 50, out.data());
  EXPECT_EQ(out, image);
  std::vector<std::uint8_t> small(40 * 30 * 3);
  w.render_into("right_hand_camera", 40, 30, small.data());  // another size from the same buffer
  EXPECT_EQ(small, w.render("right_hand_camera", 40, 30));
}

TEST(World, RendersTheScreenTextureItWasGiven) {
  World a(kScene), b(kScene);
  std::vector<std::uint8_t> red(640 * 1380 * 3), blue(640 * 1380 * 3);
  for (std::size_t i = 0; i < red.size(); i += 3) red[i] = 255, blue[i + 2] = 255;
  a.set_screen_texture(red.data(), 640, 1380);
  b.set_screen_texture(blue.data(), 640, 1380);
  for (int round = 0; round < 2; ++round) {  // interleaved renders of two worlds in one process
    auto ia = a.render("phone_top", 64, 48);
    auto ib = b.render("phone_top", 64, 48);
    ASSERT_EQ(ia.size(), 64u * 48 * 3);
    const std::size_t centre = (24 * 64 + 32) * 3;
    EXPECT_GT(ia[centre], 200);
    EXPECT_LT(ia[centre + 2], 60);
    EXPECT_GT(ib[centre + 2], 200);
    EXPECT_LT(ib[centre], 60);
  }
  EXPECT_EQ(a.render_backend(), "osmesa");
}

TEST(World, CameraIntrinsicsFollowFovy) {
  World w(kScene);
  Eigen::Matrix3d K = w.camera_intrinsics("right_hand_camera", 640, 400);
  EXPECT_NEAR(K(0, 0), 200.0 / std::tan(0.5 * 52.7 * M_PI / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(K(0, 2), 320.0);
  EXPECT_DOUBLE_EQ(K(1, 2), 200.0);
}

}  // namespace
}  // namespace baxter::sim
