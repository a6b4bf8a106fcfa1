#include "sim/body_reality.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "sim/gravity_compensation.h"
#include "sim/mujoco_errors.h"
#include "sim/seeded_noise.h"

namespace baxter::sim {
namespace {

void check_scale(double v, const char* what) {
  if (!std::isfinite(v) || v <= 0) {
    throw std::invalid_argument(std::string("body reality: ") + what + " must be finite and > 0, got " +
                                std::to_string(v));
  }
}

int stylus_pair(const mjModel* m, int tip, int screen) {
  for (int p = 0; p < m->npair; ++p) {
    const int a = m->pair_geom1[p], b = m->pair_geom2[p];
    if ((a == tip && b == screen) || (a == screen && b == tip)) return p;
  }
  return -1;
}

}  // namespace

void apply_body_reality(mjModel* m, mjData* d, const BodyReality& r, int tip_geom, int screen_geom) {
  check_scale(r.mass_scale, "mass_scale");
  check_scale(r.damping_scale, "damping_scale");
  check_scale(r.servo_scale, "servo_scale");
  check_scale(r.tip_stiffness_scale, "tip_stiffness_scale");
  check_scale(r.tip_damping_scale, "tip_damping_scale");
  if (!std::isfinite(r.com_offset_m) || r.com_offset_m < 0) {
    throw std::invalid_argument("body reality: com_offset_m must be finite and >= 0, got " +
                                std::to_string(r.com_offset_m));
  }
  if (!std::isfinite(r.glass_friction)) throw std::invalid_argument("body reality: glass_friction is not finite");
  const bool contact = r.tip_stiffness_scale != 1 || r.tip_damping_scale != 1 || r.glass_friction >= 0;
  const int pair = contact ? stylus_pair(m, tip_geom, screen_geom) : -1;
  if (contact && pair < 0) {
    throw std::invalid_argument("body reality: the scene has no contact pair of the stylus tip and the screen");
  }
  if (contact && (m->pair_solref[mjNREF * pair] >= 0 || m->pair_solref[mjNREF * pair + 1] >= 0)) {
    throw std::invalid_argument("body reality: the stylus-screen pair's solref is not in direct form "
                                "(-stiffness -damping), so its stiffness cannot be scaled");
  }

  // The controller's figures, before anything changes.
  use_nominal_masses(m, masses_of(m));

  SeededNoise noise(r.com_seed);
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_weldid[b] == 0) continue;  // fixed to the world: the table, the phone, the pedestal
    m->body_mass[b] *= r.mass_scale;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] *= r.mass_scale;
    // A direction uniform on the sphere (three normals, normalised); drawn for every link whatever the
    // offset, so the links' directions do not depend on it.
    double v[3] = {noise.normal(), noise.normal(), noise.normal()};
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n > 0 && r.com_offset_m > 0) {
      for (int k = 0; k < 3; ++k) m->body_ipos[3 * b + k] += r.com_offset_m * v[k] / n;
    }
  }
  if (r.damping_scale != 1) {
    for (int i = 0; i < m->nv; ++i) {
      m->dof_damping[i] *= r.damping_scale;
      m->dof_frictionloss[i] *= r.damping_scale;
    }
  }
  if (r.servo_scale != 1) {
    for (int i = 0; i < m->nu; ++i) {
      if (m->actuator_biastype[i] != mjBIAS_AFFINE) continue;  // not a position servo
      m->actuator_gainprm[mjNGAIN * i] *= r.servo_scale;
      m->actuator_biasprm[mjNBIAS * i + 1] *= r.servo_scale;
      m->actuator_biasprm[mjNBIAS * i + 2] *= r.servo_scale;
    }
  }
  if (contact) {
    m->pair_solref[mjNREF * pair] *= r.tip_stiffness_scale;
    m->pair_solref[mjNREF * pair + 1] *= r.tip_damping_scale;
    if (r.glass_friction >= 0) m->pair_friction[5 * pair] = m->pair_friction[5 * pair + 1] = r.glass_friction;
  }

  // Derived constants (subtree masses, inverse weights...) from the new figures; mj_setConst works on d,
  // so its state is kept and restored.
  std::vector<mjtNum> qpos(d->qpos, d->qpos + m->nq), qvel(d->qvel, d->qvel + m->nv), ctrl(d->ctrl, d->ctrl + m->nu);
  const mjtNum time = d->time;
  call_guarded("mj_setConst", [m, d] { mj_setConst(m, d); });
  for (int b = 0; b < m->nbody; ++b) m->body_subtreemass[b] = m->body_mass[b];
  for (int b = m->nbody - 1; b > 0; --b) m->body_subtreemass[m->body_parentid[b]] += m->body_subtreemass[b];
  std::copy(qpos.begin(), qpos.end(), d->qpos);
  std::copy(qvel.begin(), qvel.end(), d->qvel);
  std::copy(ctrl.begin(), ctrl.end(), d->ctrl);
  d->time = time;
  clear_warnings(d);
  call_guarded("mj_forward", [m, d] { mj_forward(m, d); });
  throw_if_warned(d, "mj_forward");
}

}  // namespace baxter::sim
