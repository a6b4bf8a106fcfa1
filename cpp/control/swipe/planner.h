// Plans a swipe with the iLQR over the MuJoCo world: IK checks that the five waypoints are in reach
// and seeds a joint path, then the iLQR optimizes the servo-target increments against SwipeCost
// through the full physics (contacts included). The plan carries the feedback gains for execution.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/ilqr/ilqr.h"
#include "control/mujoco/mujoco_dynamics.h"
#include "control/mujoco/planning_model.h"
#include "control/mujoco/arm_ik.h"
#include "control/swipe/cost.h"
#include "control/swipe/reference.h"
#include "sim/screen_frame.h"
#include "sim/touchscreen.h"

namespace baxter::control {

// A waypoint the arm cannot reach (the phone is out of reach); what() names the waypoint.
class UnreachableWaypoint : public std::invalid_argument {
 public:
  UnreachableWaypoint(const std::string& waypoint, const std::string& message)
      : std::invalid_argument(message), waypoint_(waypoint) {}
  const std::string& waypoint() const { return waypoint_; }

 private:
  std::string waypoint_;
};

// What a plan does on the touchscreen when simulated at physics-step resolution (the cost only sees
// knots; a touch that breaks between knots is found here).
struct TouchCheck {
  int touches = 0;            // touches by the touchscreen's hysteresis rule
  int gestures = 0;           // touches that made a gesture
  int gesture = -1;           // the first gesture
  double peak_force = 0;      // N
  bool still_touching = false;
  bool simulated = false;     // false if the simulation failed
  double tracking_rms = 0;    // m: the tip to the expected contact segment, RMS over the steps in contact
  bool intended(int direction, double unsafe_force) const {
    return simulated && gestures == 1 && gesture == direction && !still_touching && peak_force <= unsafe_force;
  }
};

struct SwipePlannerSettings {
  SwipeTaskSettings task;
  SwipeCostSettings cost;
  MujocoDynamicsSettings dynamics = default_dynamics();
  ArmIkSettings ik;
  IlqrSettings ilqr = default_ilqr();
  // The planning model's contacts: geoms of these bodies (the stylus and the phone) keep their
  // collision flags, all others lose them; explicit pairs (the stylus on the screen) stay. Empty:
  // plan on the world's model unchanged (every contact; 1.6x dearer physics steps). See
  // control/mujoco/planning_model.h.
  std::vector<std::string> collision_bodies = {"stylus", "stylus_tip", "phone"};
  double reach_tolerance = 0.001;  // m: an IK residual above this makes a waypoint unreachable
  int servo_lead_knots = 3;        // the initial targets lead the IK path by the servos' lag (~40 ms), built up a knot at a time
  // The touchscreen the plan is validated against (thresholds, pixel ratio); the World's own.
  sim::TouchscreenConfig touchscreen;
  // Validate the optimized plan by simulating it; if it does not make exactly one gesture, the
  // intended one, fall back to the newest iterate (or the IK seed) that does.
  bool validate = true;
  // If no iterate makes the intended gesture, plan once more pressing harder (servo targets
  // `retry_depth_factor` x deeper, force band from `retry_force_min`): a firmer press keeps the
  // stylus from flickering off the glass.
  double retry_depth_factor = 1.6;
  double retry_force_min = 0.5;
  // The harder re-plan is also tried when the kept plan makes the intended gesture but tracks the
  // expected contact segment worse than this (m, RMS in the planning simulation) -- which happens when
  // validation had to fall back to an early iterate (e.g. the IK seed); the better-tracking valid plan wins.
  double retry_tracking_rms = 0.3e-3;

  static MujocoDynamicsSettings default_dynamics() {
    MujocoDynamicsSettings s;
    // One mjd_transitionFD a knot, reused for its 6 substeps: 6x cheaper than the exact chain and,
    // measured on the four swipes, as good a solve (benchmarks/RESULTS.md).
    s.linearized_substeps = 1;
    return s;
  }
  static IlqrSettings default_ilqr() {
    IlqrSettings s;
    s.max_iterations = 15;      // the IK seed is good: most of the gain comes in the first few steps
    s.cost_tolerance = 1e-3;    // relative: below this the tip path changes by far less than 0.1 mm
    s.gradient_tolerance = 1e-5;
    // Through stiff contact the quadratic model stops predicting once the easy gains are made; a
    // lower ceiling on mu ends a stalled solve early instead of after tens of futile rollouts.
    s.mu_max = 1e4;
    s.line_search_steps = {1.0, 0.3, 0.1, 0.03};  // two batches of two; a failed search costs two
    s.line_search_batch = 2;  // two steps a rollout batch: one each on this machine's two cores
    // A stalled solve (the model predicting gains the contact does not give) ends after two failed
    // line searches rather than after raising mu all the way to mu_max.
    s.max_rejected_line_searches = 2;
    // (A, B) at every 4th knot, interpolated between, differentiated knot by knot across touch-down
    // and lift-off: the interpolation error is ~1e-5 elsewhere (benchmarks/RESULTS.md).
    s.derivative_skip = 4;
    return s;
  }
};

struct SwipePlan {
  SwipeReference reference;
  std::vector<Eigen::VectorXd> posture;  // IK joint path, one a knot
  IlqrResult ilqr;                       // x = (q, qdot, q_target), u = delta q_target, K
  std::vector<Eigen::Vector3d> predicted_tip;  // tip along the optimized trajectory, one a knot
  std::vector<double> predicted_force;         // N, stylus-screen normal force, one a knot
  std::vector<Eigen::MatrixXd> tip_jacobian;   // d tip / d q (3 x nv) along it, one a knot, on the planning model
  double solve_s = 0;                    // wall time of plan(): IK + iLQR
  int substeps = 6;                      // physics steps a knot (as the dynamics planned them)
  bool ramp_ctrl = true;                 // targets ramp over each knot (MujocoDynamicsSettings)
  std::vector<std::string> warnings;     // non-converged solve, etc.
  std::vector<std::pair<std::string, double>> cost_terms;  // final cost split by term
  TouchCheck touch_check;                // the chosen plan, simulated
  int chosen_iterate = -1;               // index into ilqr.cost of the plan kept (-1: the last)
  SwipeCostSettings cost_settings;       // the cost it was planned with (a re-solve keeps it)
};

class SwipePlanner {
 public:
  // The model (the World's) must outlive the planner; `settings.ilqr.threads` worker copies of
  // mjData are made once.
  explicit SwipePlanner(const mjModel* model, SwipePlannerSettings settings = {});

  const SwipePlannerSettings& settings() const { return settings_; }
  const MujocoDynamics& dynamics() const { return *dynamics_; }
  // The model the planner simulates (the world's, contacts pruned to collision_bodies).
  const mjModel* planning_model() const { return model_; }

  // Plans a swipe from the arm's state in `data` (qpos, qvel, ctrl of the same model) onto the screen
  // where `screen` says it is (the world's true frame, or an estimate of it); `board` in its pixels.
  // Throws UnreachableWaypoint if a waypoint is out of reach.
  SwipePlan plan(const mjData* data, game::Direction direction, const BoardRect& board,
                 const sim::ScreenFrame& screen);
  // One planning attempt with explicit task and cost settings (plan() calls it, and retries).
  SwipePlan plan_with(const mjData* data, game::Direction direction, const BoardRect& board,
                      const sim::ScreenFrame& screen, const SwipeTaskSettings& task,
                      const SwipeCostSettings& cost_settings);

  // Warm re-solve: the same swipe from the current state in `data`, `knots_elapsed` knots after the
  // previous plan began, starting from the previous plan's (shifted) controls, with an iteration
  // budget of its own (the seed is already near the optimum).
  SwipePlan replan(const mjData* data, const SwipePlan& previous, int knots_elapsed = 0, int max_iterations = 3);

 private:
  TouchCheck check_touches(const Eigen::VectorXd& x0, const std::vector<Eigen::VectorXd>& u,
                           const SwipeReference& reference) const;
  SwipePlan solve(const Eigen::VectorXd& x0, SwipeReference reference, std::vector<Eigen::VectorXd> posture,
                  std::vector<Eigen::VectorXd> u_initial, int max_iterations, const SwipeCostSettings& cost_settings);

  ModelPtr planning_model_;
  const mjModel* model_;  // planning_model_: same layout as the world's, so the world's mjData reads in it
  SwipePlannerSettings settings_;
  std::unique_ptr<MujocoDynamics> dynamics_;
  std::unique_ptr<ArmIk> ik_;
  mjData* scratch_ = nullptr;  // for IK
 public:
  ~SwipePlanner();
  SwipePlanner(const SwipePlanner&) = delete;
  SwipePlanner& operator=(const SwipePlanner&) = delete;
};

// The reference of a swipe `k` knots later (the first k knots dropped).
SwipeReference shift_reference(const SwipeReference& reference, int k);

}  // namespace baxter::control
