#include "sim/gravity_compensation.h"

#include <memory>
#include <mutex>
#include <unordered_map>

namespace baxter::sim {
namespace {

mjfGeneric g_previous_passive = nullptr;
// Models whose compensation uses registered nominal figures (only those marked look here).
std::mutex g_nominal_mutex;
std::unordered_map<const mjModel*, std::shared_ptr<const NominalMasses>> g_nominal;

int flag_address(const mjModel* m) {
  int id = mj_name2id(m, mjOBJ_NUMERIC, "gravity_compensation");
  return id >= 0 && m->numeric_size[id] > 0 ? m->numeric_adr[id] : -1;
}

void passive_hook(const mjModel* m, mjData* d) {
  if (g_previous_passive) g_previous_passive(m, d);
  const int adr = flag_address(m);
  if (adr < 0 || m->numeric_data[adr] == 0) return;
  if (m->numeric_data[adr] == 2) {
    std::shared_ptr<const NominalMasses> nominal;
    {
      std::lock_guard<std::mutex> lock(g_nominal_mutex);
      auto it = g_nominal.find(m);
      if (it != g_nominal.end()) nominal = it->second;
    }
    if (nominal) {
      add_gravity_compensation(m, d, *nominal, d->qfrc_passive);
      return;
    }
  }
  add_gravity_compensation(m, d, d->qfrc_passive);
}

// -axis . ((com - anchor) x m g) (hinge) or -axis . m g (slide) into qfrc, joint by joint.
template <typename ComOf, typename MassOf>
void compensate(const mjModel* m, const mjData* d, ComOf com_of, MassOf mass_of, mjtNum* qfrc) {
  for (int j = 0; j < m->njnt; ++j) {
    int type = m->jnt_type[j];
    if (type != mjJNT_HINGE && type != mjJNT_SLIDE) continue;
    int body = m->jnt_bodyid[j];
    const mjtNum* axis = d->xaxis + 3 * j;
    mjtNum weight[3];  // the subtree's weight, m g
    mju_scl3(weight, m->opt.gravity, mass_of(body));
    mjtNum generalized;
    if (type == mjJNT_HINGE) {
      // Torque of the subtree's weight about the joint axis: axis . ((com - anchor) x m g).
      mjtNum arm[3], torque[3];
      mju_sub3(arm, com_of(body), d->xanchor + 3 * j);
      mju_cross(torque, arm, weight);
      generalized = mju_dot3(axis, torque);
    } else {
      generalized = mju_dot3(axis, weight);
    }
    qfrc[m->jnt_dofadr[j]] -= generalized;
  }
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
  const int adr = flag_address(m);
  return adr >= 0 && m->numeric_data[adr] != 0;
}

void add_gravity_compensation(const mjModel* m, const mjData* d, mjtNum* qfrc) {
  compensate(
      m, d, [d](int b) { return d->subtree_com + 3 * b; }, [m](int b) { return m->body_subtreemass[b]; }, qfrc);
}

NominalMasses masses_of(const mjModel* m) {
  NominalMasses n;
  n.mass.assign(m->body_mass, m->body_mass + m->nbody);
  n.ipos.assign(m->body_ipos, m->body_ipos + 3 * m->nbody);
  return n;
}

void add_gravity_compensation(const mjModel* m, const mjData* d, const NominalMasses& nominal, mjtNum* qfrc) {
  // The subtrees' nominal masses and centres of mass at the current kinematics (children come after
  // their parents in MuJoCo's body order, so one backward pass sums each subtree).
  thread_local std::vector<mjtNum> mass, moment;
  const int nb = m->nbody;
  mass.assign(nb, 0.0);
  moment.assign(3 * nb, 0.0);
  for (int b = nb - 1; b >= 0; --b) {
    mjtNum com[3];
    mju_rotVecMat(com, nominal.ipos.data() + 3 * b, d->xmat + 9 * b);
    mju_addTo3(com, d->xpos + 3 * b);
    mass[b] += nominal.mass[b];
    for (int k = 0; k < 3; ++k) moment[3 * b + k] += nominal.mass[b] * com[k];
    if (b > 0) {
      const int p = m->body_parentid[b];
      mass[p] += mass[b];
      for (int k = 0; k < 3; ++k) moment[3 * p + k] += moment[3 * b + k];
    }
  }
  thread_local std::vector<mjtNum> centre;
  centre.assign(3 * nb, 0.0);
  for (int b = 0; b < nb; ++b) {
    if (mass[b] > 0) mju_scl3(centre.data() + 3 * b, moment.data() + 3 * b, 1.0 / mass[b]);
  }
  compensate(
      m, d, [](int b) { return centre.data() + 3 * b; }, [](int b) { return mass[b]; }, qfrc);
}

void use_nominal_masses(mjModel* m, NominalMasses nominal) {
  const int adr = flag_address(m);
  if (adr < 0 || m->numeric_data[adr] == 0) return;  // the model is not compensated at all
  {
    std::lock_guard<std::mutex> lock(g_nominal_mutex);
    g_nominal[m] = std::make_shared<const NominalMasses>(std::move(nominal));
  }
  m->numeric_data[adr] = 2;
}

void forget_nominal_masses(const mjModel* m) {
  std::lock_guard<std::mutex> lock(g_nominal_mutex);
  g_nominal.erase(m);
}

}  // namespace baxter::sim
