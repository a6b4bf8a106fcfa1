// Baxter's joint loop in the World on the project's scene: commands sampled at the loop's rate and
// delayed by its latency, the backlash's dead band, the encoders' seeded noise, and the exact loop.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sim/world.h"

namespace baxter::sim {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

TEST(JointLoop, TheExactLoopPassesCommandsAndReadsTheTruth) {
  World w(kScene);
  EXPECT_TRUE(w.joint_loop().exact());
  w.set_qpos(viewing_qpos());
  w.step((viewing_qpos().array() + 0.01).matrix(), 3);
  EXPECT_EQ(w.servo_targets(), w.state().ctrl);
  EXPECT_EQ(w.measured_state().qpos, w.state().qpos);
  EXPECT_EQ(w.measured_state().qvel, w.state().qvel);
}

TEST(JointLoop, CommandsAreSampledAtItsRateAndArriveAfterItsLatency) {
  World w(kScene);
  JointLoopConfig c;
  c.command_hz = 100;  // a sample every 5 steps of 2 ms
  c.latency_s = 0.006;  // 3 steps
  w.set_joint_loop(c);
  const Eigen::VectorXd q0 = viewing_qpos();
  w.set_qpos(q0);
  for (int k = 0; k < 40; ++k) {
    Eigen::VectorXd u = q0;
    u[3] += (k + 1) * 1e-4;  // a ramp: the command during step k
    w.step(u, 1);
    // The last sample that has arrived: taken at step s (a multiple of 5), arrived 3 steps later.
    const int s = k >= 3 ? 5 * ((k - 3) / 5) : -1;
    const double expected = s >= 0 ? q0[3] + (s + 1) * 1e-4 : q0[3];
    EXPECT_NEAR(w.servo_targets()[3], expected, 1e-12) << "step " << k;
    EXPECT_EQ(w.state().ctrl[3], u[3]);  // ctrl stays the command
  }
}

TEST(JointLoop, SettingAStateEmptiesTheLoop) {
  World w(kScene);
  JointLoopConfig c;
  c.command_hz = 100, c.latency_s = 0.015;
  w.set_joint_loop(c);
  w.set_qpos(viewing_qpos());
  w.step((viewing_qpos().array() + 0.02).matrix(), 4);
  const Eigen::VectorXd q1 = (viewing_qpos().array() - 0.01).matrix();
  w.set_qpos(q1);
  EXPECT_EQ(w.servo_targets(), q1);
}

TEST(JointLoop, BacklashIsADeadBand) {
  World w(kScene);
  JointLoopConfig c;
  c.backlash_rad = 2e-3;  // +-1 mrad
  w.set_joint_loop(c);
  const Eigen::VectorXd q0 = viewing_qpos();
  w.set_qpos(q0);
  Eigen::VectorXd u = q0;
  u[3] += 0.5e-3;  // inside the band: the servo does not pull
  w.step(u, 500);
  EXPECT_LT(std::abs(w.state().qpos[3] - q0[3]), 0.05e-3);
  u[3] = q0[3] + 3e-3;  // beyond it: the joint stops 1 mrad short
  w.step(u, 500);
  EXPECT_NEAR(w.state().qpos[3] - q0[3], 2e-3, 0.2e-3);
}

TEST(JointLoop, EncodersReadSeededNoiseThatChangesWithEachStep) {
  World a(kScene), b(kScene), other(kScene);
  JointLoopConfig c;
  c.command_hz = 100;
  c.encoder_noise_rad = 1e-4;
  c.seed = 11;
  a.set_joint_loop(c);
  b.set_joint_loop(c);
  c.seed = 12;
  other.set_joint_loop(c);
  for (World* w : {&a, &b, &other}) w->set_qpos(viewing_qpos());
  EXPECT_EQ(a.measured_state().qpos, a.measured_state().qpos);  // the same reading until the next step
  double sq = 0, sqv = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    for (World* w : {&a, &b, &other}) w->step(1);
    const WorldState m = a.measured_state(), t = a.state();
    EXPECT_EQ(m.qpos, b.measured_state().qpos);
    if (k < 5) {
      EXPECT_NE(m.qpos, other.measured_state().qpos);
    }
    sq += (m.qpos - t.qpos).squaredNorm();
    sqv += (m.qvel - t.qvel).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sq / (7.0 * n)), 1e-4, 0.1e-4);
  EXPECT_NEAR(std::sqrt(sqv / (7.0 * n)), std::sqrt(2.0) * 1e-4 * 100, 0.1 * std::sqrt(2.0) * 1e-2);
}

TEST(JointLoop, RejectsBadSettings) {
  World w(kScene);
  JointLoopConfig c;
  c.latency_s = -0.001;
  EXPECT_THROW(w.set_joint_loop(c), std::invalid_argument);
  c = JointLoopConfig{};
  c.command_hz = NAN;
  EXPECT_THROW(w.set_joint_loop(c), std::invalid_argument);
}

}  // namespace
}  // namespace baxter::sim
