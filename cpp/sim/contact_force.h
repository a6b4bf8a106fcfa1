// The normal forces between two geoms, from one physics step's contacts: what the touchscreen reads,
// and what the swipe planner, its cost and the execution of its plans measure.
#pragma once

#include <mujoco/mujoco.h>

#include <algorithm>

namespace baxter::sim {

// Calls fn(contact, normal_force) for every contact between geoms a and b (either order) in d that is
// in the constraint solver and pushes (normal force > 0, N, from mj_contactForce). Returns whether d
// has a contact of any other pair.
template <typename Fn>
bool for_each_pair_force(const mjModel* m, const mjData* d, int a, int b, Fn fn) {
  bool other = false;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (!((c.geom1 == a && c.geom2 == b) || (c.geom1 == b && c.geom2 == a))) {
      other = true;
      continue;
    }
    if (c.efc_address < 0) continue;
    mjtNum wrench[6];
    mj_contactForce(m, d, i, wrench);  // contact frame: wrench[0] is the normal force
    const double f = std::max<double>(0.0, wrench[0]);
    if (f > 0) fn(c, f);
  }
  return other;
}

// The normal force between geoms a and b summed over their contacts (N); `other`, if given: whether
// a contact of any other pair exists.
inline double pair_force(const mjModel* m, const mjData* d, int a, int b, bool* other = nullptr) {
  double force = 0;
  const bool others = for_each_pair_force(m, d, a, b, [&force](const mjContact&, double f) { force += f; });
  if (other) *other = others;
  return force;
}

}  // namespace baxter::sim
