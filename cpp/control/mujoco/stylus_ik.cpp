#include "control/mujoco/stylus_ik.h"
#include "control/mujoco/skew.h"

#include <stdexcept>

namespace baxter::control {
StylusIk::StylusIk(const mjModel* model, const std::string& body, StylusIkSettings settings,
                   Eigen::Vector3d axis_local)
    : model_(model), settings_(settings), axis_local_(axis_local.normalized()) {
  if (!model) throw std::invalid_argument("StylusIk: model is null");
  if (model->nq != model->nv) throw std::invalid_argument("StylusIk: only hinge/slide joints (nq == nv)");
  body_ = mj_name2id(model, mjOBJ_BODY, body.c_str());
  if (body_ < 0) throw std::invalid_argument("StylusIk: the model has no body '" + body + "'");
  const int n = model->nv;
  lower_ = Eigen::VectorXd::Constant(n, -1e10);
  upper_ = Eigen::VectorXd::Constant(n, 1e10);
  for (int j = 0; j < model->njnt; ++j) {
    if (!model->jnt_limited[j]) continue;
    const int a = model->jnt_qposadr[j];
    lower_[a] = model->jnt_range[2 * j] + settings_.limit_margin;
    upper_[a] = model->jnt_range[2 * j + 1] - settings_.limit_margin;
  }
}

void StylusIk::forward(mjData* d, const Eigen::VectorXd& q, Eigen::Vector3d& p, Eigen::Vector3d& axis) const {
  for (int i = 0; i < model_->nq; ++i) d->qpos[i] = q[i];
  mj_kinematics(model_, d);
  mj_comPos(model_, d);
  p = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body_);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * body_);
  axis = R * axis_local_;
}

StylusIkResult StylusIk::solve(mjData* d, const Eigen::Vector3d& target, const Eigen::Vector3d& axis_world,
                               const Eigen::VectorXd& seed) const {
  const int n = model_->nv;
  if (seed.size() != n) throw std::invalid_argument("StylusIk: seed has the wrong size");
  const Eigen::Vector3d za = axis_world.normalized();
  StylusIkResult r;
  r.q = seed.cwiseMax(lower_).cwiseMin(upper_);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, n), jr(3, n);
  const double wa = settings_.axis_weight, wp = settings_.posture_weight;
  Eigen::Vector3d p, axis;
  for (r.iterations = 0; r.iterations < settings_.max_iterations; ++r.iterations) {
    forward(d, r.q, p, axis);
    const Eigen::Vector3d ep = p - target;
    const Eigen::Vector3d ea = axis - za;
    r.position_error = ep.norm();
    r.axis_error = ea.norm();
    if (r.position_error < settings_.position_tolerance && r.axis_error < settings_.axis_tolerance) {
      r.converged = true;
      break;
    }
    mj_jacBody(model_, d, jp.data(), jr.data(), body_);
    // d axis / dq = omega x axis = -[axis]x J_rot.
    const Eigen::MatrixXd Ja = -skew(axis) * jr;
    const Eigen::MatrixXd Jp = jp;
    Eigen::MatrixXd H = Jp.transpose() * Jp + wa * wa * Ja.transpose() * Ja;
    Eigen::VectorXd g = Jp.transpose() * ep + wa * wa * Ja.transpose() * ea + wp * wp * (r.q - seed);
    H.diagonal().array() += wp * wp + settings_.damping;
    const Eigen::VectorXd dq = -H.ldlt().solve(g);
    r.q = (r.q + dq).cwiseMax(lower_).cwiseMin(upper_);
  }
  if (!r.converged) {
    forward(d, r.q, p, axis);
    r.position_error = (p - target).norm();
    r.axis_error = (axis - za).norm();
  }
  return r;
}

}  // namespace baxter::control
