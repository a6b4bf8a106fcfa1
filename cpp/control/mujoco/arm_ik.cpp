#include "control/mujoco/arm_ik.h"

#include <stdexcept>

#include "control/mujoco/model_data.h"
#include "control/mujoco/skew.h"

namespace baxter::control {

ArmIk::ArmIk(const mjModel* model, const std::string& frame, Frame kind, ArmIkSettings settings,
             Eigen::Vector3d axis_local)
    : model_(model), kind_(kind), settings_(settings), axis_local_(axis_local.normalized()) {
  if (!model) throw std::invalid_argument("ArmIk: model is null");
  if (model->nq != model->nv) throw std::invalid_argument("ArmIk: only hinge/slide joints (nq == nv)");
  const bool camera = kind == Frame::kCamera;
  id_ = mj_name2id(model, camera ? mjOBJ_CAMERA : mjOBJ_BODY, frame.c_str());
  if (id_ < 0) {
    throw std::invalid_argument(std::string("ArmIk: the model has no ") + (camera ? "camera" : "body") + " '" +
                                frame + "'");
  }
  body_ = camera ? model->cam_bodyid[id_] : id_;
  joint_limits(model, settings_.limit_margin, lower_, upper_);
}

const mjtNum* ArmIk::frame_position(const mjData* d) const {
  return kind_ == Frame::kCamera ? d->cam_xpos + 3 * id_ : d->xpos + 3 * id_;
}

ArmIk::Rotation ArmIk::frame_rotation(const mjData* d) const {
  return Rotation(kind_ == Frame::kCamera ? d->cam_xmat + 9 * id_ : d->xmat + 9 * id_);
}

void ArmIk::kinematics(mjData* d, const Eigen::VectorXd& q) const {
  for (int i = 0; i < model_->nq; ++i) d->qpos[i] = q[i];
  mj_kinematics(model_, d);
  mj_comPos(model_, d);                              // what mj_jac needs
  if (kind_ == Frame::kCamera) mj_camlight(model_, d);  // camera poses
}

void ArmIk::forward(mjData* d, const Eigen::VectorXd& q, Eigen::Vector3d& p, Eigen::Vector3d& axis) const {
  kinematics(d, q);
  p = Eigen::Map<const Eigen::Vector3d>(frame_position(d));
  axis = frame_rotation(d) * axis_local_;
}

Eigen::Matrix4d ArmIk::pose(mjData* d, const Eigen::VectorXd& q) const {
  if (q.size() != model_->nq) throw std::invalid_argument("ArmIk: q has the wrong size");
  kinematics(d, q);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = frame_rotation(d);
  T.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(frame_position(d));
  return T;
}

template <int K>
ArmIkResult ArmIk::solve_axes(mjData* d, const Eigen::Vector3d& target, const std::array<Eigen::Vector3d, K>& local,
                              const std::array<Eigen::Vector3d, K>& world, const Eigen::VectorXd& seed) const {
  const int n = model_->nv;
  if (seed.size() != n) throw std::invalid_argument("ArmIk: seed has the wrong size");
  ArmIkResult r;
  r.q = seed.cwiseMax(lower_).cwiseMin(upper_);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, n), jr(3, n);
  const double wa = settings_.axis_weight, wp = settings_.posture_weight;
  Eigen::Vector3d p;
  std::array<Eigen::Vector3d, K> axis;
  Eigen::Matrix<double, 3 * K, 1> ea;  // the axes minus their targets, stacked
  Eigen::MatrixXd Ja(3 * K, n);        // d ea / dq
  auto errors = [&] {
    p = Eigen::Map<const Eigen::Vector3d>(frame_position(d));
    const Rotation R = frame_rotation(d);
    for (int i = 0; i < K; ++i) {
      axis[i] = R * local[i];
      ea.template segment<3>(3 * i) = axis[i] - world[i];
    }
    r.position_error = (p - target).norm();
    r.axis_error = ea.norm();
  };
  for (r.iterations = 0; r.iterations < settings_.max_iterations; ++r.iterations) {
    kinematics(d, r.q);
    errors();
    if (r.position_error < settings_.position_tolerance && r.axis_error < settings_.axis_tolerance) {
      r.converged = true;
      break;
    }
    mj_jac(model_, d, jp.data(), jr.data(), frame_position(d), body_);
    // d axis / dq = omega x axis = -[axis]x J_rot.
    if constexpr (K == 1) {
      Ja = -skew(axis[0]) * jr;
    } else {
      for (int i = 0; i < K; ++i) Ja.middleRows(3 * i, 3) = -skew(axis[i]) * jr;
    }
    const Eigen::Vector3d ep = p - target;
    const Eigen::MatrixXd Jp = jp;
    Eigen::MatrixXd H = Jp.transpose() * Jp + wa * wa * Ja.transpose() * Ja;
    Eigen::VectorXd g = Jp.transpose() * ep + wa * wa * Ja.transpose() * ea + wp * wp * (r.q - seed);
    H.diagonal().array() += wp * wp + settings_.damping;
    const Eigen::VectorXd dq = -H.ldlt().solve(g);
    r.q = (r.q + dq).cwiseMax(lower_).cwiseMin(upper_);
  }
  if (!r.converged) {
    kinematics(d, r.q);
    errors();
  }
  return r;
}

ArmIkResult ArmIk::solve(mjData* d, const Eigen::Vector3d& target, const Eigen::Vector3d& axis_world,
                         const Eigen::VectorXd& seed) const {
  return solve_axes<1>(d, target, {axis_local_}, {axis_world.normalized()}, seed);
}

ArmIkResult ArmIk::solve_pose(mjData* d, const Eigen::Vector3d& target, const Eigen::Matrix3d& rotation,
                              const Eigen::VectorXd& seed) const {
  return solve_axes<3>(d, target, {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()},
                       {rotation.col(0).normalized(), rotation.col(1).normalized(), rotation.col(2).normalized()},
                       seed);
}

}  // namespace baxter::control
