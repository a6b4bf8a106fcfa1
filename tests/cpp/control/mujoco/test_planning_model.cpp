// The planner's model: contacts pruned to the named bodies, everything else the world's.
#include <gtest/gtest.h>

#include <string>

#include "control/mujoco/planning_model.h"
#include "sim/world.h"

namespace baxter::control {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

TEST(PlanningModel, OnlyTheNamedBodiesKeepTheirCollisionFlags) {
  sim::World world(kScene);
  const mjModel* m = world.model();
  ModelPtr p = make_planning_model(m, {"stylus", "phone"});
  ASSERT_EQ(p->ngeom, m->ngeom);
  const int stylus = mj_name2id(m, mjOBJ_BODY, "stylus"), phone = mj_name2id(m, mjOBJ_BODY, "phone");
  int kept = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = m->geom_bodyid[g];
    if (b == stylus || b == phone) {
      EXPECT_EQ(p->geom_contype[g], m->geom_contype[g]);
      EXPECT_EQ(p->geom_conaffinity[g], m->geom_conaffinity[g]);
      kept += (m->geom_contype[g] || m->geom_conaffinity[g]) ? 1 : 0;
    } else {
      EXPECT_EQ(p->geom_contype[g], 0) << mj_id2name(m, mjOBJ_GEOM, g);
      EXPECT_EQ(p->geom_conaffinity[g], 0);
    }
  }
  EXPECT_EQ(count_colliding_geoms(p.get()), kept);
  EXPECT_LT(count_colliding_geoms(p.get()), count_colliding_geoms(m)) << "the arm and the table no longer collide";
  EXPECT_EQ(p->npair, m->npair) << "the stylus-on-screen pair stays";
  EXPECT_EQ(p->nv, m->nv);
  EXPECT_EQ(p->opt.timestep, m->opt.timestep);
}

TEST(PlanningModel, EmptyListCopiesUnchangedAndUnknownBodyIsNamed) {
  sim::World world(kScene);
  ModelPtr same = make_planning_model(world.model(), {});
  EXPECT_EQ(count_colliding_geoms(same.get()), count_colliding_geoms(world.model()));
  try {
    make_planning_model(world.model(), {"stylus", "no_such_body"});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_body"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_planning_model(nullptr, {}), std::invalid_argument);
}

TEST(PlanningModel, FreeSpaceStepIsTheWorldsStep) {
  // Away from the phone the pruned contacts are not touched, so one knot of physics is identical.
  sim::World world(kScene);
  const mjModel* m = world.model();
  ModelPtr p = make_planning_model(m, {"stylus", "stylus_tip", "phone"});
  mjData* a = mj_makeData(m);
  mjData* b = mj_makeData(p.get());
  const Eigen::VectorXd q = sim::viewing_qpos();
  for (mjData* d : {a, b}) {
    for (int i = 0; i < 7; ++i) d->qpos[i] = d->ctrl[i] = q[i];
  }
  for (int s = 0; s < 50; ++s) {
    mj_step(m, a);
    mj_step(p.get(), b);
  }
  for (int i = 0; i < m->nv; ++i) EXPECT_DOUBLE_EQ(a->qpos[i], b->qpos[i]);
  mj_deleteData(a);
  mj_deleteData(b);
}

}  // namespace
}  // namespace baxter::control
