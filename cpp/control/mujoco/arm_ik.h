// Inverse kinematics of a frame on the arm -- the stylus tip, the hand camera -- on the MuJoCo model
// itself, so that it agrees with the simulated arm exactly: damped Gauss-Newton with joint limits and
// a pull toward the seed in the null space. The target is the frame's position and either one tool axis
// (the stylus pointing along the screen's normal: 5 task DOF) or its whole orientation (the camera:
// 6). The swipe planner checks its waypoints and seeds its joint path with it; Python poses the arm
// and the camera with it (bindings/bind_control.cpp).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <array>
#include <string>

namespace baxter::control {

struct ArmIkSettings {
  int max_iterations = 200;
  double position_tolerance = 1e-5;  // m
  double axis_tolerance = 1e-4;      // |axis - target axis| (summed in quadrature over the axes), ~rad
  double axis_weight = 0.1;          // m per unit axis error: 1 rad of tilt costs like 10 cm of offset
  double posture_weight = 1e-3;      // pull toward the seed in the null space (7 joints, 5 or 6 task DOF)
  double damping = 1e-6;             // Levenberg damping of the normal equations
  double limit_margin = 0.02;        // rad kept away from each joint limit
};

struct ArmIkResult {
  Eigen::VectorXd q;
  double position_error = 0;  // m
  double axis_error = 0;
  int iterations = 0;
  bool converged = false;
};

class ArmIk {
 public:
  // Which kind of MuJoCo object `frame` names: a body (its origin and axes) or a camera (its position
  // and axes: it looks along its -z with +y up).
  enum class Frame { kBody, kCamera };

  // `axis_local`: the frame's tool axis for solve(position, axis) (+z: the stylus points along its
  // body z). std::invalid_argument for a model with free or ball joints or an unknown frame.
  ArmIk(const mjModel* model, const std::string& frame, Frame kind = Frame::kBody, ArmIkSettings settings = {},
        Eigen::Vector3d axis_local = Eigen::Vector3d::UnitZ());

  // Joints that put the frame at `position` with its tool axis along `axis_world`, near `seed`. Works
  // on the scratch `data` (its qpos is overwritten). Joints are the model's dofs (nq == nv).
  ArmIkResult solve(mjData* data, const Eigen::Vector3d& position, const Eigen::Vector3d& axis_world,
                    const Eigen::VectorXd& seed) const;
  // The same with the whole orientation: the frame's axes (columns) along those of `rotation`.
  ArmIkResult solve_pose(mjData* data, const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                         const Eigen::VectorXd& seed) const;

  // The frame's position and tool axis at q (data's qpos overwritten; kinematics run).
  void forward(mjData* data, const Eigen::VectorXd& q, Eigen::Vector3d& position, Eigen::Vector3d& axis) const;
  // The frame's pose at q as a 4x4 homogeneous matrix (data's qpos overwritten; kinematics run).
  Eigen::Matrix4d pose(mjData* data, const Eigen::VectorXd& q) const;

  const mjModel* model() const { return model_; }
  Eigen::VectorXd lower() const { return lower_; }
  Eigen::VectorXd upper() const { return upper_; }
  const ArmIkSettings& settings() const { return settings_; }

 private:
  using Rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
  // The frame's origin and rotation from data's current kinematics.
  const mjtNum* frame_position(const mjData* d) const;
  Rotation frame_rotation(const mjData* d) const;
  void kinematics(mjData* d, const Eigen::VectorXd& q) const;
  // Gauss-Newton on the position and K axes: local[i] of the frame along world[i].
  template <int K>
  ArmIkResult solve_axes(mjData* d, const Eigen::Vector3d& target, const std::array<Eigen::Vector3d, K>& local,
                         const std::array<Eigen::Vector3d, K>& world, const Eigen::VectorXd& seed) const;

  const mjModel* model_;
  Frame kind_;
  int id_;    // the body or camera
  int body_;  // the body that carries the frame
  ArmIkSettings settings_;
  Eigen::Vector3d axis_local_;
  Eigen::VectorXd lower_, upper_;  // joint limits with the margin applied
};

}  // namespace baxter::control
