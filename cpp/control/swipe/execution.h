// Executes a planned swipe in the World with the plan's feedback gains,
//   u_t = u_bar_t + K_t (x_t - x_bar_t),  q_target ramps to q_target + u_t over the knot's substeps
//   (each knot from a zero solver warm start, as planned),
// and measures what happened: the tip path and contact force at every physics step, the touches and
// gestures the touchscreen registered, and the tracking of the expected path while in contact.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "control/swipe/planner.h"
#include "sim/touchscreen.h"
#include "sim/world.h"

namespace baxter::control {

struct SwipeExecution {
  std::vector<double> time;             // s, world time at each physics step
  std::vector<Eigen::Vector3d> tip;     // stylus tip at each physics step
  std::vector<double> force;            // N, stylus-screen normal force at each physics step
  std::vector<Eigen::VectorXd> qpos;    // the world's qpos at the end of each knot (for videos)
  std::vector<sim::Touch> touches;      // touches completed during the swipe (in order)
  int gesture = sim::kNoGesture;        // the gesture of the first touch that registered one
  bool registered_intended = false;     // exactly one gesture, the planned direction
  bool still_touching = false;          // the stylus was still on the glass at the end
  double peak_force = 0;                // N
  bool unsafe_force = false;            // a touch above the touchscreen's unsafe force (5 N)
  int other_contact_steps = 0;          // physics steps with any contact other than stylus-screen
  int contact_steps = 0;                // physics steps with stylus-screen force > 0
  // Tracking of the expected path while in contact (distance from the tip to the polyline's
  // contact segment, touch start -> touch end, which lies press_depth into the glass, moved by the
  // execution's intended_offset), and its part in the plane of the glass alone.
  double tracking_rms_m = 0, tracking_max_m = 0;
  double tracking_plane_rms_m = 0, tracking_plane_max_m = 0;
  std::string error;                    // a MuJoCo error that stopped the swipe ("" if none)
};

// How the plan's gains are used.
//   kOpenLoop:   u_t = u_bar_t (the plan's targets).
//   kFull:       u_t = u_bar_t + K_t (x_t - x_bar_t).
//   kTangential: the plan's targets, corrected by the tip's lag in the plane of the glass only: with the
//                plan's tip Jacobian J_t (made on the planning model at x_bar_t) and the normal n of the
//                glass the plan was made on (reference.screen.normal), from the encoders' q_t,
//                  e_t = (I - n n^T) (intended_offset + J_t (q_bar_t - q_t))   (where the tip is wanted less
//                                                                      where it is, to first order),
//                the targets end knot t at q_target_bar_{t+1} + kTangentialGain J_t^+ e_t through the
//                approach and the descent; on the glass and while lifting off it the correction of the last
//                knot before the touch is held. The stylus lands where it is wanted, and its press and drag
//                are the plan's open-loop ones: the plan's gains K are made on the model's contact, and a glass
//                a few hundredths of a mm off the estimate reads to them as a deviation to push away with
//                newtons; this reads only the tip's in-plane position.
//                Needs nq = nv = nu with actuator i on dof i (the arm), and plan.tip_jacobian.
enum class SwipeFeedback : int { kOpenLoop = 0, kFull = 1, kTangential = 2 };
// Joint target (J^+) per tip lag (m/m). `baxter2048 swipes --reality nominal --seed 1`'s trial 108 (servos
// x0.76, masses x1.15, glass friction 0.56) tracks its swipe to 1.19 mm RMS open loop, 0.58 / 0.36 / 0.24 mm
// at 0.5 / 0.75 / 1, at a peak force of 2.11 N open loop, 2.35 / 2.30 / 2.11 N.
constexpr double kTangentialGain = 1.0;

// Runs the plan from the world's current state (which should be the plan's x0). feedback = false
// plays the nominal controls open loop (for comparison).
// A plan is a correction around its own start: executed from an arm this far (rad, on any joint) from the
// plan's first state it would drag the arm across the workspace, so execute_swipe refuses it
// (std::invalid_argument naming the joint) instead. The robot's re-capture poses lie within 0.05 rad.
constexpr double kMaxStartJointError = 0.25;

// intended_offset (m, world): where the tip is wanted lies this far from the plan's reference. A robot
// whose arm sags plans on a glass moved against the sag (and a little into the glass, to press), so
// that the sagging tip meets the glass where it believes it is: the tracking is measured there, on the
// robot's own believed glass, not on the moved one the plan aimed at.
SwipeExecution execute_swipe(sim::World& world, const SwipePlan& plan, SwipeFeedback feedback,
                             const Eigen::Vector3d& intended_offset = Eigen::Vector3d::Zero());
inline SwipeExecution execute_swipe(sim::World& world, const SwipePlan& plan, bool feedback = true,
                                    const Eigen::Vector3d& intended_offset = Eigen::Vector3d::Zero()) {
  return execute_swipe(world, plan, feedback ? SwipeFeedback::kFull : SwipeFeedback::kOpenLoop, intended_offset);
}

}  // namespace baxter::control
