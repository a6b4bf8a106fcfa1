// MujocoDynamics on a small inline MJCF (a 2-link arm with position servos over a box it can press
// on): purity of step(), chained mjd_transitionFD against a central difference of the whole knot
// (free motion and in contact), gravity compensation, and bad-model errors.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

#include "control/ilqr/ilqr.h"
#include "control/mujoco/mujoco_dynamics.h"

namespace baxter::control {
namespace {

// Vertical-plane 2-link arm (x-z plane), shoulder at z = 0.5; tip sphere can touch the box below.
const char* kTwoLinkArm = R"(
<mujoco>
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="Euler" cone="pyramidal"/>
  <custom><numeric name="gravity_compensation" data="1"/></custom>
  <worldbody>
    <geom name="box" type="box" pos="0.45 0 0.05" size="0.2 0.2 0.05"/>
    <body name="upper" pos="0 0 0.5">
      <joint name="j1" type="hinge" axis="0 1 0" damping="0.5" armature="0.02" range="-3 3" limited="true"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="1" contype="0" conaffinity="0"/>
      <body name="fore" pos="0.3 0 0">
        <joint name="j2" type="hinge" axis="0 1 0" damping="0.5" armature="0.02" range="-3 3" limited="true"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.015" mass="0.5" contype="0" conaffinity="0"/>
        <geom name="tip_geom" type="sphere" pos="0.3 0 0" size="0.01" mass="0.01"/>
        <site name="tip" pos="0.3 0 -0.01" size="0.002"/>
      </body>
    </body>
  </worldbody>
  <contact>
    <pair geom1="tip_geom" geom2="box" condim="3" friction="0.3 0.3" solref="-1200 -25" solimp="0.95 0.99 0.001 0.5 2"/>
  </contact>
  <actuator>
    <general joint="j1" ctrllimited="true" ctrlrange="-3 3" gaintype="fixed" gainprm="200" biastype="affine" biasprm="0 -200 -10"/>
    <general joint="j2" ctrllimited="true" ctrlrange="-3 3" gaintype="fixed" gainprm="100" biastype="affine" biasprm="0 -100 -5"/>
  </actuator>
</mujoco>)";

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

ModelPtr load_xml(const std::string& xml) {
  char error[1000] = "";
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "model.xml", static_cast<int>(xml.size()));
  const int i = mj_findFileVFS(&vfs, "model.xml");
  std::memcpy(vfs.filedata[i], xml.data(), xml.size());
  mjModel* m = mj_loadXML("model.xml", &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (!m) throw std::runtime_error(std::string("test model: ") + error);
  return ModelPtr(m);
}

// State with the tip resting ~1 mm into the box top (z = 0.1): found by stepping the servo there.
Eigen::VectorXd pressing_state(const MujocoDynamics& dyn) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(dyn.state_dim());
  // Positive angles tilt the links down; at (0.5, 0.45) the tip sphere hangs just above the box top
  // at x = 0.44 m; the servo target is 0.03 rad further down, so the arm pushes into the box.
  x << 0.5, 0.45, 0, 0, 0.5, 0.45;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2);
  u << 0.03, 0.0;
  Eigen::VectorXd xn;
  for (int k = 0; k < 40; ++k) {
    EXPECT_TRUE(dyn.step(x, u, xn, 0));
    x = xn;
    u.setZero();
  }
  return x;
}

TEST(MujocoDynamics, StepIsAPureFunctionOfStateAndControl) {
  ModelPtr m = load_xml(kTwoLinkArm);
  MujocoDynamics dyn(m.get(), 2);
  EXPECT_EQ(dyn.state_dim(), 6);
  EXPECT_EQ(dyn.control_dim(), 2);
  EXPECT_NEAR(dyn.knot_duration(), 0.012, 1e-12);
  Eigen::VectorXd x(6);
  x << 0.3, -0.4, 0.1, 0.2, 0.3, -0.4;
  Eigen::VectorXd u = Eigen::Vector2d(0.01, -0.02);
  Eigen::VectorXd a, b, c;
  ASSERT_TRUE(dyn.step(x, u, a, 0));
  ASSERT_TRUE(dyn.step(x, u, b, 1));
  Eigen::VectorXd y = x;
  y[0] += 0.5;
  ASSERT_TRUE(dyn.step(y, u, c, 0));  // dirty the worker's warm start in between
  ASSERT_TRUE(dyn.step(x, u, c, 0));
  EXPECT_EQ((a - b).norm(), 0.0);
  EXPECT_EQ((a - c).norm(), 0.0);
  EXPECT_NEAR(a[4], 0.31, 1e-15) << "ctrl' = ctrl + u is carried in the state";
}

TEST(MujocoDynamics, GravityCompensationHoldsThePose) {
  ModelPtr m = load_xml(kTwoLinkArm);
  std::string xml = kTwoLinkArm;
  const std::string numeric = R"(<custom><numeric name="gravity_compensation" data="1"/></custom>)";
  xml.erase(xml.find(numeric), numeric.size());
  ModelPtr m_plain = load_xml(xml);
  MujocoDynamics with(m.get(), 1), without(m_plain.get(), 1);
  EXPECT_TRUE(with.gravity_compensation());
  EXPECT_FALSE(without.gravity_compensation());
  Eigen::VectorXd x(6), xa, xb;
  x << 0.2, 0.3, 0, 0, 0.2, 0.3;
  Eigen::VectorXd a = x, b = x;
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(with.step(a, Eigen::Vector2d::Zero(), xa, 0));
    ASSERT_TRUE(without.step(b, Eigen::Vector2d::Zero(), xb, 0));
    a = xa;
    b = xb;
  }
  EXPECT_LT((a.head(2) - x.head(2)).norm(), 1e-6);
  EXPECT_GT((b.head(2) - x.head(2)).norm(), 1e-3) << "without compensation the servo sags";
}

// Chained mjd_transitionFD against the generic central difference of the whole 6-substep knot.
// Centered transition FD must agree to 1e-5 everywhere; the solver's default forward mode agrees to
// 1e-5 in free motion, while in stiff contact its O(eps) truncation error is larger: there it must
// agree to `forward_relative_tolerance` relative to the largest entry.
void expect_transition_fd_matches_central(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                          const mjModel* m, bool expect_contact,
                                          double forward_relative_tolerance) {
  MujocoDynamics fast(m, 1);
  MujocoDynamics reference(m, 1, MujocoDynamicsSettings{6, false, 6, true});
  FiniteDifferenceSettings forward;  // the solver's default: forward, 1e-6
  FiniteDifferenceSettings central;
  central.mode = FiniteDifferenceMode::kCentral;
  Eigen::MatrixXd A, B, Ac, Bc, Ar, Br;
  ASSERT_TRUE(reference.linearize(x, u, central, Ar, Br, 0));
  ASSERT_TRUE(fast.linearize(x, u, central, Ac, Bc, 0));
  ASSERT_TRUE(fast.linearize(x, u, forward, A, B, 0));
  if (expect_contact) {
    mjData* d = fast.data(0);
    fast.set_state(d, x);
    mj_forward(m, d);
    ASSERT_GT(d->ncon, 0) << "the test state must be in contact";
  }
  EXPECT_LE((Ac - Ar).lpNorm<Eigen::Infinity>(), 1e-5) << "A\n" << Ac << "\nref\n" << Ar;
  EXPECT_LE((Bc - Br).lpNorm<Eigen::Infinity>(), 1e-5) << "B\n" << Bc << "\nref\n" << Br;
  const double scale = std::max(1.0, Ar.lpNorm<Eigen::Infinity>());
  EXPECT_LE((A - Ar).lpNorm<Eigen::Infinity>(), forward_relative_tolerance * scale);
  EXPECT_LE((B - Br).lpNorm<Eigen::Infinity>(), forward_relative_tolerance * scale);
  EXPECT_GT(A.norm(), 1.0);
}

TEST(MujocoDynamics, ChainedTransitionFdMatchesCentralDifferenceInFreeMotion) {
  ModelPtr m = load_xml(kTwoLinkArm);
  Eigen::VectorXd x(6);
  x << 0.3, -0.4, 0.5, -0.7, 0.35, -0.5;
  expect_transition_fd_matches_central(x, Eigen::Vector2d(0.01, -0.01), m.get(), false, 1e-5);
}

TEST(MujocoDynamics, ChainedTransitionFdMatchesCentralDifferenceInContact) {
  ModelPtr m = load_xml(kTwoLinkArm);
  MujocoDynamics dyn(m.get(), 1);
  const Eigen::VectorXd x = pressing_state(dyn);
  expect_transition_fd_matches_central(x, Eigen::Vector2d(0.0, 0.002), m.get(), true, 5e-4);
}

TEST(MujocoDynamics, IlqrReachesATargetThroughMujoco) {
  ModelPtr m = load_xml(kTwoLinkArm);
  MujocoDynamics dyn(m.get(), 2);
  // Quadratic pull of the joint state to a target pose, small effort on the increments.
  class PoseCost : public Cost {
   public:
    double running(int, const Eigen::VectorXd& x, const Eigen::VectorXd& u, int) const override {
      return (x.head(2) - target).squaredNorm() + 1e-2 * u.squaredNorm();
    }
    double terminal(const Eigen::VectorXd& x, int) const override {
      return 50 * (x.head(2) - target).squaredNorm() + x.segment(2, 2).squaredNorm();
    }
    void running_derivatives(int, const Eigen::VectorXd& x, const Eigen::VectorXd& u, CostDerivatives& d,
                             int) const override {
      d.lx.head(2) = 2 * (x.head(2) - target);
      d.lxx.diagonal().head(2).setConstant(2);
      d.lu = 2e-2 * u;
      d.luu.diagonal().setConstant(2e-2);
    }
    void terminal_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& lx, Eigen::MatrixXd& lxx,
                              int) const override {
      lx.head(2) = 100 * (x.head(2) - target);
      lx.segment(2, 2) = 2 * x.segment(2, 2);
      lxx.diagonal().head(2).setConstant(100);
      lxx.diagonal().segment(2, 2).setConstant(2);
    }
    Eigen::Vector2d target{0.6, -0.8};
  } cost;
  Ilqr solver(dyn, cost);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
  IlqrResult r = solver.solve(x0, std::vector<Eigen::VectorXd>(60, Eigen::VectorXd::Zero(2)));
  for (size_t i = 1; i < r.cost.size(); ++i) EXPECT_LE(r.cost[i], r.cost[i - 1]);
  EXPECT_LT((r.x.back().head(2) - cost.target).norm(), 0.03);
  EXPECT_EQ(r.status, IlqrStatus::kConverged);
}

TEST(MujocoDynamics, RejectsUnsupportedModelsAndBadSizes) {
  ModelPtr free_body = load_xml(R"(<mujoco><worldbody><body><freejoint/><geom size="0.1"/>
      <body><joint name="j"/><geom size="0.1"/></body></body></worldbody>
      <actuator><motor joint="j"/></actuator></mujoco>)");
  EXPECT_THROW(MujocoDynamics(free_body.get(), 1), std::invalid_argument);
  EXPECT_THROW(MujocoDynamics(nullptr, 1), std::invalid_argument);
  ModelPtr m = load_xml(kTwoLinkArm);
  EXPECT_THROW(MujocoDynamics(m.get(), 0), std::invalid_argument);
  MujocoDynamics dyn(m.get(), 1);
  Eigen::VectorXd xn;
  EXPECT_THROW(dyn.step(Eigen::VectorXd::Zero(5), Eigen::VectorXd::Zero(2), xn, 0), std::invalid_argument);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  x[2] = std::nan("");
  EXPECT_FALSE(dyn.step(x, Eigen::VectorXd::Zero(2), xn, 0)) << "a NaN state is a failed step";
  EXPECT_THROW(dyn.step(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(2), xn, 3), std::out_of_range);
}

}  // namespace
}  // namespace baxter::control
