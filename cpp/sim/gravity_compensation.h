// Baxter's joint controllers cancel gravity on the arm (Rethink's "gravity compensation"), so the
// position servos only fight dynamics. We model that as a passive force: for a model whose MJCF has
// <custom><numeric name="gravity_compensation" data="1"/></custom>, every MuJoCo step of that model
// (ours, iLQR's finite differences, anyone's mj_step) adds -g(q) to qfrc_passive through mjcb_passive.
#pragma once

#include <mujoco/mujoco.h>

namespace baxter::sim {

// Installs the mjcb_passive hook once per process (chaining to a hook installed before it).
void install_gravity_compensation();

// True if the model asks for gravity compensation (the custom numeric above is present and non-zero).
bool wants_gravity_compensation(const mjModel* m);

// qfrc += -(generalized gravity force) for the hinge and slide joints, from the subtree centres of mass
// of the current mj_comPos (MuJoCo fills them before mj_passive).
void add_gravity_compensation(const mjModel* m, const mjData* d, mjtNum* qfrc);

}  // namespace baxter::sim
