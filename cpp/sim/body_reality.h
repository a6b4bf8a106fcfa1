// The true arm and glass against the model: a World's model edited in place so that its links, joints,
// servos and the stylus's contact with the glass differ from the figures the robot plans with. The
// model's gravity compensation keeps the nominal figures (Baxter's controller compensates with its
// URDF's masses, not the true ones): see gravity_compensation.h.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <string>

namespace baxter::sim {

struct BodyReality {
  double mass_scale = 1;           // every moving link's mass (and inertia) times this
  double com_offset_m = 0;         // each moving link's centre of mass moved this far, in a random direction
  std::uint64_t com_seed = 0;      // ... drawn from this seed
  double damping_scale = 1;        // joint damping and friction loss times this
  double servo_scale = 1;          // the position servos' kp and kv times this
  double tip_stiffness_scale = 1;  // the stylus-glass contact's stiffness (direct solref) times this
  double tip_damping_scale = 1;    // ... and its damping
  double glass_friction = -1;      // the stylus-glass contact's sliding friction; < 0: the model's
};

// Edits m (then mj_setConst, keeping d's state) for the world whose stylus tip geom and screen geom are
// given. The moving links are the bodies welded to a joint (body_weldid != 0). Registers the model's
// nominal masses for its gravity compensation first. std::invalid_argument for a scale that is not
// positive, a negative offset, or a scene without a direct-solref stylus-screen contact pair when the
// contact is to change.
void apply_body_reality(mjModel* m, mjData* d, const BodyReality& body, int tip_geom, int screen_geom);

}  // namespace baxter::sim
