// The swipe's cost for the iLQR, over MuJoCo state x = (q, qdot, q_target), u = delta q_target:
//   tracking of the reference tip path (the paper's Q terms; in contact split into in-plane and
//   normal parts), the terminal tracking Q(X - X_N), control effort R u, stylus axis along the screen
//   normal, a posture prior from IK, a normal-force band while touching and no contact elsewhere
//   (force and clearance), joint-limit and joint-velocity barriers.
// Every term is smooth and has Gauss-Newton derivatives from MuJoCo's Jacobians; the normal force is
// taken as the servos' quasi-static push through the tip (see evaluate()), and the actual contact
// force (mj_forward) serves for diagnostics. No contact elsewhere is a clearance barrier.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "control/ilqr/cost.h"
#include "control/swipe/reference.h"

namespace baxter::control {

struct SwipeCostWeights {
  // Tip tracking, per m^2. Loose on the approach (its path is free, only its end matters), tight on
  // descent and lift, tightest in contact and split there: in-plane error is what the touchscreen
  // sees; the normal direction is mostly governed by the force band.
  double approach = 1e2;
  double track = 3e4;
  double contact_plane = 1e6;
  double contact_normal = 3e4;
  double terminal = 1e5;          // Q(X - X_N): the lift-off point at the end of the horizon
  double terminal_velocity = 1.0;  // per (rad/s)^2 at the end: arrive at rest
  double axis = 30;              // per unit^2 of (stylus axis + screen normal)
  double velocity = 1e-3;        // per (rad/s)^2: a little damping of the joint motion
  double contact_normal_velocity = 1e3;  // per (m/s)^2 of tip speed along the normal while touching:
                                         // damps hopping on the stiff glass
  // R, per rad^2 of target increment per knot. 10: at 1 the short swipe's first knots kicked the arm
  // off from rest past the joints' acceleration limits (s0 to 22 rad/s^2 in 9 of 400 trials; 10 keeps
  // every joint within them: robot/settings.py JOINT_ACCELERATION_LIMITS).
  double effort = 10.0;
  double posture = 1e-2;         // per rad^2 from the IK joint path (resolves the 2 redundant DOF)
  double force_band = 30;        // per N^2 outside [force_min, force_max] while touching
  double clearance = 1e5;        // per m^2 below `clearance_height` on the approach and the hold
  double penetration = 1e8;      // per m^2 of tip height above -min_penetration while touching
  double joint_limit = 1e3;      // per rad^2 past (limit - limit_margin), for q and q_target
  double joint_velocity = 10;    // per (rad/s)^2 past max_joint_velocity
};

struct SwipeCostSettings {
  SwipeCostWeights weights;
  double force_min = 0.3;   // N: the band while touching (the touchscreen registers from 0.1 N)
  double force_max = 1.5;   // N
  double clearance_height = 0.004;  // m above the glass outside the swipe's own descent/lift
  // The scene's soft contact carries the push at almost no penetration (microns) and its detection
  // switches off at zero distance, so a tip that drifts to the surface flickers off and on -- and the
  // touchscreen sees several touches. Keeping the planned tip this far into the glass avoids it.
  double min_penetration = 10e-6;   // m
  double limit_margin = 0.05;       // rad
  double max_joint_velocity = 1.5;  // rad/s (Baxter's slowest joints are rated ~1.5-2 rad/s)
  std::string tip_body = "stylus_tip";
  std::string tip_geom = "stylus_tip_geom";
  std::string screen_geom = "screen";
};

class SwipeCost : public Cost {
 public:
  // reference: the swipe; posture: horizon + 1 joint vectors (IK of the reference); workers: scratch
  // mjData copies (one per solver thread). The model must outlive this object.
  SwipeCost(const mjModel* model, int workers, SwipeReference reference, std::vector<Eigen::VectorXd> posture,
            SwipeCostSettings settings = {});
  ~SwipeCost() override;
  SwipeCost(const SwipeCost&) = delete;
  SwipeCost& operator=(const SwipeCost&) = delete;

  int max_workers() const override { return static_cast<int>(data_.size()); }
  bool nonnegative() const override { return true; }  // every term is a weighted square
  double running(int t, const Eigen::VectorXd& x, const Eigen::VectorXd& u, int worker) const override;
  double terminal(const Eigen::VectorXd& x, int worker) const override;
  void running_derivatives(int t, const Eigen::VectorXd& x, const Eigen::VectorXd& u, CostDerivatives& out,
                           int worker) const override;
  void terminal_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& lx, Eigen::MatrixXd& lxx,
                            int worker) const override;

  // The cost split by term, summed over a trajectory (x: N + 1 states, u: N controls).
  enum class Term : int {
    k_tracking, k_axis, k_velocity, k_joint_velocity, k_posture, k_joint_limit, k_effort, k_clearance,
    k_penetration, k_normal_velocity, k_force_band
  };
  static constexpr int kTermCount = 11;
  static const char* term_name(Term term);
  std::array<double, kTermCount> breakdown(const std::vector<Eigen::VectorXd>& x,
                                           const std::vector<Eigen::VectorXd>& u) const;

  const SwipeReference& reference() const { return reference_; }
  const SwipeCostSettings& settings() const { return settings_; }
  bool touching_knot(int t) const;

  // Diagnostics at a state: stylus tip position, and the normal force on the screen (N).
  Eigen::Vector3d tip_position(const Eigen::VectorXd& x, int worker) const;
  // d tip / d q at a state (3 x nv), on the cost's model.
  Eigen::MatrixXd tip_jacobian(const Eigen::VectorXd& x, int worker) const;
  double contact_force(const Eigen::VectorXd& x, int worker) const;

 private:
  struct Kinematics {
    Eigen::Vector3d p, axis;
    Eigen::MatrixXd Jp, Jaxis;  // 3 x nv
  };
  void kinematics(const Eigen::VectorXd& x, int worker, bool jacobians, Kinematics& k) const;
  double force_at(const Eigen::VectorXd& x, mjData* d) const;
  // Servo torques at x and their derivatives along q, qdot and q_target (diagonal).
  void servo_torque(const Eigen::VectorXd& x, Eigen::VectorXd& tau, Eigen::VectorXd& dq, Eigen::VectorXd& dv,
                    Eigen::VectorXd& dt) const;
  // The cost of one knot and optionally its derivatives (out == nullptr: value only).
  double evaluate(int t, bool terminal, const Eigen::VectorXd& x, const Eigen::VectorXd* u, int worker,
                  CostDerivatives* out, double* terms = nullptr) const;

  const mjModel* model_;
  SwipeReference reference_;
  std::vector<Eigen::VectorXd> posture_;
  SwipeCostSettings settings_;
  int nq_, nv_, nu_;
  int tip_body_, tip_geom_, screen_geom_;
  Eigen::VectorXd lower_, upper_;  // joint limits minus margin (q and q_target share them)
  std::vector<mjData*> data_;
};

}  // namespace baxter::control
