// ContactGate on the project's scene: whatever it calls impossible really has no contact (a fuzz
// against MuJoCo's own collision detection, with the geom poses of a different, nearby qpos, as the
// gate sees them during a rollout), it is not vacuous, and MujocoDynamics with the gate steps and
// linearizes a swipe through contact bit for bit as without it.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <random>
#include <string>

#include "control/mujoco/contact_gate.h"
#include "control/mujoco/mujoco_dynamics.h"
#include "control/mujoco/planning_model.h"
#include "control/swipe/planner.h"
#include "sim/world.h"

namespace baxter::control {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

// A planned swipe (from the viewing pose, through contact) shared by the tests.
const SwipePlan& nominal_swipe(sim::World& world) {
  static SwipePlan plan = [&world] {
    world.set_qpos(sim::viewing_qpos());
    SwipePlannerSettings s;
    s.touchscreen = world.touchscreen().config();
    SwipePlanner planner(world.model(), s);
    return planner.plan(world.data(), game::kLeft, BoardRect{40, 400, 600, 960}, world.screen_frame());
  }();
  return plan;
}

bool is_explicit_pair(const mjModel* m, int g1, int g2) {
  for (int p = 0; p < m->npair; ++p) {
    if ((m->pair_geom1[p] == g1 && m->pair_geom2[p] == g2) || (m->pair_geom1[p] == g2 && m->pair_geom2[p] == g1)) {
      return true;
    }
  }
  return false;
}

void fuzz(const mjModel* m, const SwipePlan& plan, int samples, unsigned seed) {
  ContactGate gate(m);
  ASSERT_TRUE(gate.usable());
  ASSERT_GT(gate.num_pairs(), 0);
  mjData* seen = mj_makeData(m);   // the gate's view: poses at kin_qpos
  mjData* truth = mj_makeData(m);  // MuJoCo's collision detection at qpos
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  int none = 0, pairs_only = 0, any = 0, contacts_seen = 0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::VectorXd& x = plan.ilqr.x[rng() % plan.ilqr.x.size()];
    mjtNum q[7], kin[7];
    const double spread = i % 2 ? 0.002 : 0.02;  // near the nominal, and farther off it
    for (int j = 0; j < 7; ++j) {
      q[j] = x[j] + spread * unit(rng);
      kin[j] = q[j] + 0.01 * unit(rng) * (i % 3 == 0 ? 0 : 1);  // poses up to 0.01 rad a joint stale
    }
    mju_copy(seen->qpos, kin, 7);
    mj_kinematics(m, seen);
    mju_copy(seen->qpos, q, 7);
    const ContactGate::Possible verdict = gate.possible(seen, q, kin);
    mju_copy(truth->qpos, q, 7);
    mj_kinematics(m, truth);
    mj_collision(m, truth);
    contacts_seen += truth->ncon > 0;
    if (verdict == ContactGate::Possible::kNone) {
      ++none;
      EXPECT_EQ(truth->ncon, 0) << "sample " << i << ": the gate called a contact impossible";
    } else if (verdict == ContactGate::Possible::kExplicitPairs) {
      ++pairs_only;
      for (int c = 0; c < truth->ncon; ++c) {
        EXPECT_TRUE(is_explicit_pair(m, truth->contact[c].geom1, truth->contact[c].geom2))
            << "sample " << i << ": a filtered pair touched while the gate allowed explicit pairs only";
      }
    } else {
      ++any;
    }
  }
  mj_deleteData(seen);
  mj_deleteData(truth);
  // Not vacuous: the samples include contacts and the gate passes a good share of the free ones.
  EXPECT_GT(contacts_seen, samples / 10);
  EXPECT_GT(none, samples / 5);
  EXPECT_GT(pairs_only + any, samples / 10);
}

TEST(ContactGate, NeverCallsAContactImpossibleOnThePlanningModel) {
  sim::World world(kScene);
  const SwipePlan& plan = nominal_swipe(world);
  ModelPtr planning = make_planning_model(world.model(), SwipePlannerSettings{}.collision_bodies);
  fuzz(planning.get(), plan, 4000, 1);
}

TEST(ContactGate, NeverCallsAContactImpossibleOnTheFullWorld) {
  sim::World world(kScene);
  const SwipePlan& plan = nominal_swipe(world);
  // The world's model: the arm against the table (a box), the floor (a plane), the phone.
  fuzz(world.model(), plan, 3000, 2);
}

TEST(ContactGate, GatedDynamicsAreBitIdenticalThroughContact) {
  sim::World world(kScene);
  const SwipePlan& plan = nominal_swipe(world);
  ModelPtr planning = make_planning_model(world.model(), SwipePlannerSettings{}.collision_bodies);
  MujocoDynamicsSettings on, off;
  on.linearized_substeps = off.linearized_substeps = 1;
  off.gate_contacts = false;
  MujocoDynamics gated(planning.get(), 1, on), plain(planning.get(), 1, off);
  ASSERT_NE(gated.contact_gate(), nullptr);
  ASSERT_EQ(plain.contact_gate(), nullptr);
  Eigen::VectorXd xa = plan.ilqr.x[0], xb = xa, na, nb;
  int touching = 0;
  FiniteDifferenceSettings fd;
  for (size_t t = 0; t < plan.ilqr.u.size(); ++t) {
    ASSERT_TRUE(gated.step(xa, plan.ilqr.u[t], na, 0));
    ASSERT_TRUE(plain.step(xb, plan.ilqr.u[t], nb, 0));
    touching += plain.data(0)->ncon > 0;
    for (int i = 0; i < na.size(); ++i) ASSERT_EQ(na[i], nb[i]) << "knot " << t << " entry " << i;
    xa = na;
    xb = nb;
    Eigen::MatrixXd Aa, Ba, Ab, Bb;
    ASSERT_TRUE(gated.linearize(plan.ilqr.x[t], plan.ilqr.u[t], fd, Aa, Ba, 0));
    ASSERT_TRUE(plain.linearize(plan.ilqr.x[t], plan.ilqr.u[t], fd, Ab, Bb, 0));
    ASSERT_TRUE(Aa == Ab && Ba == Bb) << "knot " << t;
  }
  const SwipeTaskSettings task;
  EXPECT_GT(touching, (task.knot_touch_end - task.knot_touch_start) / 3) << "the swipe touches the glass";
  EXPECT_GT(gated.gated_steps(0), gated.steps(0) / 3) << "most of the approach skips collision detection";
  EXPECT_GT(gated.pairs_only_steps(0), 0) << "on the glass only the stylus-screen pair is tested";
  EXPECT_EQ(plain.gated_steps(0), 0);
}

}  // namespace
}  // namespace baxter::control
