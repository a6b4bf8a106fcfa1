// The planner's own copy of the world's model, with contacts pruned to the ones a swipe can make.
//
// Collision detection is half of a physics step in the full scene (measured: 12.1 us a step, 7.2 of
// them in collision, at the viewing pose; see benchmarks/RESULTS.md): every arm link's cylinder is
// tested against the table, whose bounding sphere covers the whole workspace, by MuJoCo's general
// convex collider. A swipe touches the phone with the stylus and nothing else, so the planning copy
// keeps collision flags only on the geoms of the named bodies (the stylus and the phone) plus the
// model's explicit contact pairs; everything else -- dynamics, actuators, gravity compensation, the
// stylus-screen contact -- is the world's. Execution still runs in the full world, where any other
// contact would be seen (and the cost keeps the tip clear of the glass outside the swipe).
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

namespace baxter::control {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;

// A copy of `model` in which only geoms attached to one of `collision_bodies` keep their
// contype/conaffinity (explicit <pair>s are kept). An empty list copies the model unchanged.
// Throws std::invalid_argument naming a body that the model does not have.
ModelPtr make_planning_model(const mjModel* model, const std::vector<std::string>& collision_bodies);

// Geoms that can collide (non-zero contype or conaffinity) in a model.
int count_colliding_geoms(const mjModel* model);

}  // namespace baxter::control
