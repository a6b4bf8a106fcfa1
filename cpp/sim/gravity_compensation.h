// Baxter's joint controllers cancel gravity on the arm (Rethink's "gravity compensation"), so the
// position servos only fight dynamics. We model that as a passive force: for a model whose MJCF has
// <custom><numeric name="gravity_compensation" data="1"/></custom>, every MuJoCo step of that model
// (ours, iLQR's finite differences, anyone's mj_step) adds -g(q) to qfrc_passive through mjcb_passive.
//
// The controller computes g(q) from its own (URDF) figures. A model whose masses were changed to be the
// true arm's (body_reality.h) registers its nominal masses and centres of mass first: its compensation
// then uses those, and the servos hold the difference -- as on the real arm.
#pragma once

#include <mujoco/mujoco.h>

#include <vector>

namespace baxter::sim {

// Installs the mjcb_passive hook once per process (chaining to a hook installed before it).
void install_gravity_compensation();

// True if the model asks for gravity compensation (the custom numeric above is present and non-zero).
bool wants_gravity_compensation(const mjModel* m);

// qfrc += -(generalized gravity force) for the hinge and slide joints, from the subtree centres of mass
// of the current mj_comPos (MuJoCo fills them before mj_passive).
void add_gravity_compensation(const mjModel* m, const mjData* d, mjtNum* qfrc);

// The figures a compensation computes with: each body's mass and centre of mass in its own frame.
struct NominalMasses {
  std::vector<mjtNum> mass;  // nbody
  std::vector<mjtNum> ipos;  // nbody x 3
};
NominalMasses masses_of(const mjModel* m);

// The same compensation from `nominal` figures and d's current kinematics (xpos, xmat, xanchor, xaxis).
void add_gravity_compensation(const mjModel* m, const mjData* d, const NominalMasses& nominal, mjtNum* qfrc);

// From now on m's compensation uses `nominal` (m's own figures until then; a copy of m uses its own).
// Marks m (its gravity_compensation numeric becomes 2) so that only marked models look the figures up.
// forget_nominal_masses(m) before m is deleted.
void use_nominal_masses(mjModel* m, NominalMasses nominal);
void forget_nominal_masses(const mjModel* m);

}  // namespace baxter::sim
