// A conservative test that no contact can arise in a physics step, so that the step may skip
// collision detection (a model copy with mjDSBL_CONTACT) and still be the same step.
//
// Why: in the swipe planner's model most steps are far from the glass (the approach from the viewing
// pose, the hover and the lift), yet every step paid for collision detection: the broad phase and,
// because the tip's bounding sphere overlaps the screen's for the whole swipe, a narrow-phase call
// every step -- 2.3-3.3 of a step's 7-9 us. When no contact is possible, a step without collision
// detection gives the bit-identical result (no contacts either way; the warm start is the
// unconstrained acceleration either way).
//
// How: for every geom pair the model could make a contact from (contype/conaffinity-compatible
// pairs of bodies not welded together, without MuJoCo's parent filter -- more pairs only make the test more
// cautious -- plus the explicit <pair>s), a lower bound on their distance from the geom poses of the
// last kinematics pass (mjData.geom_xpos/xmat, computed at the joint positions `kin_qpos`):
// - each geom is covered by spheres in its own frame (a sphere: itself; a capsule or cylinder: four
//   spheres along its axis; anything else: its bounding sphere);
// - against a box: the distance from each sphere's centre to the box minus its radius; against a
//   plane: the centre's height above the plane minus its radius; otherwise centre distance minus
//   both radii;
// - minus how far either geom can have moved since: sum_j |q_j - kin_qpos_j| R_jg, where R_jg bounds
//   the distance from joint j's axis to any point of geom g (the joint offset plus the body offsets
//   down the tree plus the geom's offset and bounding radius: configuration-independent), exact for
//   finite rotations, not just to first order;
// - minus the pair's contact margin and a slack for finite-difference perturbations.
// If every pair's bound is positive, no contact can be found at the current joint positions; if every
// filtered (non-<pair>) pair's is, only the explicit pairs can make contacts, and a model copy
// without the filtered ones (all contype/conaffinity zero) finds the same contacts in less time.
#pragma once

#include <mujoco/mujoco.h>

#include <vector>

namespace baxter::control {

class ContactGate {
 public:
  enum class Possible {
    kNone,           // no contact can arise
    kExplicitPairs,  // only the model's <pair>s can make contacts
    kAny,
  };

  // `slack` (m) is added to every margin: it covers the finite-difference perturbations of qpos
  // around the state the step starts from (1e-6 rad x a metre of lever arm = 1e-6 m; 1e-4 is ample).
  explicit ContactGate(const mjModel* model, double slack = 1e-4);

  // Which contacts can arise at joint positions `qpos`, given geom poses in `d` that were computed at
  // `kin_qpos`: kNone only if no geom pair can touch. kAny whenever in doubt. O(pairs x spheres); no
  // allocation.
  Possible possible(const mjData* d, const mjtNum* qpos, const mjtNum* kin_qpos) const;

  int num_pairs() const { return static_cast<int>(pairs_.size()); }
  // False when the model has something the bound does not cover (mocap bodies with colliding geoms,
  // joints other than hinge and slide): then possible() is always kAny.
  bool usable() const { return usable_; }

 private:
  struct Sphere {
    double center[3];  // in the geom frame
    double radius;
  };
  struct Pair {
    int geom1, geom2;
    double margin;
    bool explicit_pair;  // a <pair> (else found by contype/conaffinity filtering)
  };
  bool impossible(const mjData* d, const Pair& p, const mjtNum* qpos, const mjtNum* kin_qpos) const;
  double pair_bound(const mjData* d, const Pair& p) const;
  double motion_bound(int geom, const mjtNum* qpos, const mjtNum* kin_qpos) const;

  const mjModel* model_;
  double slack_;
  bool usable_ = true;
  std::vector<Pair> pairs_;
  std::vector<std::vector<Sphere>> spheres_;                // per geom
  std::vector<std::vector<std::pair<int, double>>> lever_;  // per geom: (dof, R_jg) of the joints moving it
};

}  // namespace baxter::control
