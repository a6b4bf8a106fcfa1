// The true arm in the World on the project's scene: the moving links' masses and centres of mass,
// the servos, the stylus-glass contact; gravity compensated with the model's figures; a joint stall.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/gravity_compensation.h"
#include "sim/world.h"

namespace baxter::sim {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

int body(const World& w, const char* name) { return mj_name2id(w.model(), mjOBJ_BODY, name); }

int stylus_pair(const World& w) {
  const mjModel* m = w.model();
  for (int p = 0; p < m->npair; ++p) {
    if (m->pair_geom1[p] == w.touchscreen().tip_geom() || m->pair_geom2[p] == w.touchscreen().tip_geom()) return p;
  }
  return -1;
}

// The largest joint drift (rad) of the arm held at the viewing pose for 1 s.
double drift(World& w) {
  w.set_qpos(viewing_qpos());
  w.step(500);
  return (w.state().qpos - viewing_qpos()).cwiseAbs().maxCoeff();
}

TEST(BodyReality, ScalesTheMovingLinksOnly) {
  World model(kScene), w(kScene);
  BodyReality r;
  r.mass_scale = 1.1;
  r.com_offset_m = 0.01;
  r.com_seed = 4;
  w.apply_body_reality(r);
  for (const char* name : {"right_upper_shoulder", "right_lower_forearm", "right_hand"}) {
    const int b = body(w, name);
    EXPECT_NEAR(w.model()->body_mass[b], 1.1 * model.model()->body_mass[b], 1e-12) << name;
    Eigen::Vector3d d;
    for (int k = 0; k < 3; ++k) d[k] = w.model()->body_ipos[3 * b + k] - model.model()->body_ipos[3 * b + k];
    EXPECT_NEAR(d.norm(), 0.01, 1e-12) << name;
  }
  EXPECT_EQ(w.model()->body_mass[body(w, "phone")], model.model()->body_mass[body(w, "phone")]);
  double sum = 0;
  for (int b = 1; b < w.model()->nbody; ++b) sum += w.model()->body_mass[b];
  EXPECT_NEAR(w.model()->body_subtreemass[0], sum, 1e-9);
  // The same seed moves the centres of mass the same way; another seed another.
  World again(kScene), other(kScene);
  again.apply_body_reality(r);
  r.com_seed = 5;
  other.apply_body_reality(r);
  const int b = body(w, "right_upper_elbow");
  EXPECT_EQ(w.model()->body_ipos[3 * b], again.model()->body_ipos[3 * b]);
  EXPECT_NE(w.model()->body_ipos[3 * b], other.model()->body_ipos[3 * b]);
}

TEST(BodyReality, GravityIsCompensatedWithTheModelsFigures) {
  World model(kScene), light(kScene), heavy(kScene);
  BodyReality same;
  same.damping_scale = 1.0001;  // the body edited, its masses the model's
  light.apply_body_reality(same);
  BodyReality more;
  more.mass_scale = 1.15;
  heavy.apply_body_reality(more);
  EXPECT_LT(drift(model), 1e-9);
  EXPECT_LT(drift(light), 1e-9);   // the nominal figures, where they are the true ones, compensate exactly
  EXPECT_GT(drift(heavy), 2e-4);   // 15 % more arm than the compensation: the servos hold the rest
  EXPECT_LT(drift(heavy), 5e-3);
}

TEST(BodyReality, ServosAndTheStylusContactChange) {
  World model(kScene), w(kScene);
  BodyReality r;
  r.servo_scale = 0.8;
  r.tip_stiffness_scale = 1.3;
  r.tip_damping_scale = 0.7;
  r.glass_friction = 0.55;
  w.apply_body_reality(r);
  const mjModel *a = model.model(), *b = w.model();
  for (int i = 0; i < a->nu; ++i) {
    EXPECT_NEAR(b->actuator_gainprm[mjNGAIN * i], 0.8 * a->actuator_gainprm[mjNGAIN * i], 1e-9);
    EXPECT_NEAR(b->actuator_biasprm[mjNBIAS * i + 1], 0.8 * a->actuator_biasprm[mjNBIAS * i + 1], 1e-9);
    EXPECT_NEAR(b->actuator_biasprm[mjNBIAS * i + 2], 0.8 * a->actuator_biasprm[mjNBIAS * i + 2], 1e-9);
  }
  const int p = stylus_pair(w);
  ASSERT_GE(p, 0);
  EXPECT_NEAR(b->pair_solref[mjNREF * p], 1.3 * a->pair_solref[mjNREF * p], 1e-9);
  EXPECT_NEAR(b->pair_solref[mjNREF * p + 1], 0.7 * a->pair_solref[mjNREF * p + 1], 1e-9);
  EXPECT_EQ(b->pair_friction[5 * p], 0.55);
  EXPECT_EQ(b->pair_friction[5 * p + 1], 0.55);
  EXPECT_EQ(a->pair_friction[5 * p], 0.3);  // the model world is untouched
}

TEST(BodyReality, RejectsBadFiguresAndASecondApply) {
  World w(kScene);
  BodyReality r;
  r.mass_scale = 0;
  EXPECT_THROW(w.apply_body_reality(r), std::invalid_argument);
  r = BodyReality{};
  r.com_offset_m = NAN;
  EXPECT_THROW(w.apply_body_reality(r), std::invalid_argument);
  r = BodyReality{};
  w.apply_body_reality(r);
  EXPECT_THROW(w.apply_body_reality(r), std::logic_error);
}

TEST(JointStall, TheNextJointToMoveLosesItsTorqueForAWhile) {
  World w(kScene), twin(kScene);
  const Eigen::VectorXd q0 = viewing_qpos();
  for (World* x : {&w, &twin}) x->set_qpos(q0);
  w.stall_next_motion(0.1, 0.2);
  EXPECT_EQ(w.stalls_pending(), 1);
  w.step(q0, 50);  // holding still: nothing stalls
  twin.step(q0, 50);
  EXPECT_TRUE(w.stalls().empty());
  const double limit = w.model()->actuator_forcerange[2 * 1 + 1];
  const int dof = w.model()->jnt_dofadr[w.model()->actuator_trnid[2 * 1]];
  const double friction = w.model()->dof_frictionloss[dof];
  Eigen::VectorXd u = q0;
  double lag = 0, twin_lag = 0;
  for (int k = 1; k <= 150; ++k) {  // s1 commanded away at 0.5 rad/s
    u[1] = q0[1] - 0.5 * 0.002 * k;
    w.step(u, 1);
    twin.step(u, 1);
    if (k == 50) {
      ASSERT_EQ(w.stalls().size(), 1u);
      EXPECT_EQ(w.stalls()[0].actuator, 1);
      EXPECT_NEAR(w.model()->dof_frictionloss[dof], friction + 0.9 * limit, 1e-12);
    }
    if (k == 100) lag = std::abs(w.state().qpos[1] - u[1]), twin_lag = std::abs(twin.state().qpos[1] - u[1]);
  }
  const World::Stall s = w.stalls()[0];
  EXPECT_NEAR(s.end - s.start, 0.2, 1e-9);
  EXPECT_EQ(w.stalls_pending(), 0);
  // The stalled joint lagged its command more than the twin's; after the stall its limit is back.
  EXPECT_GT(lag, twin_lag + 5e-3);
  EXPECT_EQ(w.model()->dof_frictionloss[dof], friction);
  EXPECT_THROW(w.stall_next_motion(1.5, 0.2), std::invalid_argument);
  EXPECT_THROW(w.stall_next_motion(0.1, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace baxter::sim
