#include "sim/gravity_compensation.h"

#include <mutex>

namespace baxter::sim {
namespace {

mjfGeneric g_previous_passive = nullptr;

void passive_hook(const mjModel* m, mjData* d) {
  if (g_previous_passive) g_previous_passive(m, d);
  if (wants_gravity_compensation(m)) add_gravity_compensation(m, d, d->qfrc_passive);
}

}  // namespace

void install_gravity_compensation() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (mjcb_passive != passive_hook) g_previous_passive = mjcb_passive;
    mjcb_passive = passive_hook;
  });
}

bool wants_gravity_compensation(const mjModel* m) {
  int id = mj_name2id(m, mjOBJ_NUMERIC, "gravity_compensation");
  return id >= 0 && m->numeric_size[id] > 0 && m->numeric_data[m->numeric_adr[id]] != 0;
}

void add_gravity_compensation(const mjModel* m, const mjData* d, mjtNum* qfrc) {
  for (int j = 0; j < m->njnt; ++j) {
    int type = m->jnt_type[j];
    if (type != mjJNT_HINGE && type != mjJNT_SLIDE) continue;
    int body = m->jnt_bodyid[j];
    const mjtNum* axis = d->xaxis + 3 * j;
    mjtNum weight[3];  // the subtree's weight, m g
    mju_scl3(weight, m->opt.gravity, m->body_subtreemass[body]);
    mjtNum generalized;
    if (type == mjJNT_HINGE) {
      // Torque of the subtree's weight about the joint axis: axis . ((com - anchor) x m g).
      mjtNum arm[3], torque[3];
      mju_sub3(arm, d->subtree_com + 3 * body, d->xanchor + 3 * j);
      mju_cross(torque, arm, weight);
      generalized = mju_dot3(axis, torque);
    } else {
      generalized = mju_dot3(axis, weight);
    }
    qfrc[m->jnt_dofadr[j]] -= generalized;
  }
}

}  // namespace baxter::sim
