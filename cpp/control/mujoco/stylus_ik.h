// Inverse kinematics of a point on the arm (the stylus tip) with its tool axis, on the MuJoCo model
// itself (so it agrees with the simulated arm exactly): damped Gauss-Newton with joint limits. Used to
// check that swipe waypoints are reachable and to seed the iLQR with a feasible joint path.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <string>

namespace baxter::control {

struct StylusIkSettings {
  int max_iterations = 200;
  double position_tolerance = 1e-5;  // m
  double axis_tolerance = 1e-4;      // |axis - target axis|, ~rad
  double axis_weight = 0.1;          // m per unit axis error: 1 rad of tilt costs like 10 cm of offset
  double posture_weight = 1e-3;      // pull toward the seed in the null space (7 joints, 5 task DOF)
  double damping = 1e-6;             // Levenberg damping of the normal equations
  double limit_margin = 0.02;        // rad kept away from each joint limit
};

struct StylusIkResult {
  Eigen::VectorXd q;
  double position_error = 0;  // m
  double axis_error = 0;
  int iterations = 0;
  bool converged = false;
};

// Solves for joint positions that put `body`'s origin at `position` with its local `axis_local`
// (default +z: the stylus points along its body z) along `axis_world`. Works on the scratch `data`
// (its qpos is overwritten). Joints are the model's dofs (nq == nv).
class StylusIk {
 public:
  StylusIk(const mjModel* model, const std::string& body, StylusIkSettings settings = {},
           Eigen::Vector3d axis_local = Eigen::Vector3d::UnitZ());
  StylusIkResult solve(mjData* data, const Eigen::Vector3d& position, const Eigen::Vector3d& axis_world,
                       const Eigen::VectorXd& seed) const;

  // Position of the body origin and its tool axis at q (data's qpos overwritten; kinematics run).
  void forward(mjData* data, const Eigen::VectorXd& q, Eigen::Vector3d& position, Eigen::Vector3d& axis) const;
  int body() const { return body_; }
  Eigen::VectorXd lower() const { return lower_; }
  Eigen::VectorXd upper() const { return upper_; }

 private:
  const mjModel* model_;
  int body_;
  StylusIkSettings settings_;
  Eigen::Vector3d axis_local_;
  Eigen::VectorXd lower_, upper_;  // joint limits with the margin applied
};

}  // namespace baxter::control
