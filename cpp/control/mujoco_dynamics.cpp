#include "control/mujoco_dynamics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace baxter::control {

MujocoDynamics::MujocoDynamics(const mjModel* model, int workers, MujocoDynamicsSettings settings)
    : model_(model), settings_(settings) {
  if (!model) throw std::invalid_argument("MujocoDynamics: model is null");
  if (workers < 1) throw std::invalid_argument("MujocoDynamics: workers must be >= 1");
  if (settings_.substeps < 1) throw std::invalid_argument("MujocoDynamics: substeps must be >= 1");
  if (model->nq != model->nv) {
    throw std::invalid_argument("MujocoDynamics: the model has free or ball joints (nq=" +
                                std::to_string(model->nq) + " != nv=" + std::to_string(model->nv) +
                                "); only hinge and slide joints are supported");
  }
  if (model->na != 0) throw std::invalid_argument("MujocoDynamics: actuator activations (na > 0) unsupported");
  if (model->nu < 1) throw std::invalid_argument("MujocoDynamics: the model has no actuators");
  if (model->opt.integrator == mjINT_RK4) {
    throw std::invalid_argument("MujocoDynamics: mjd_transitionFD does not support the RK4 integrator");
  }
  nq_ = model->nq;
  nv_ = model->nv;
  nu_ = model->nu;
  if (settings_.gravity_compensation < 0) {
    const int id = mj_name2id(model, mjOBJ_NUMERIC, "gravity_compensation");
    gravity_compensation_ = id >= 0 && model->numeric_size[id] > 0 &&
                            model->numeric_data[model->numeric_adr[id]] != 0;
  } else {
    gravity_compensation_ = settings_.gravity_compensation != 0;
  }
  for (int w = 0; w < workers; ++w) {
    mjData* d = mj_makeData(model);
    if (!d) {
      for (mjData* e : data_) mj_deleteData(e);
      throw std::runtime_error("MujocoDynamics: mj_makeData failed");
    }
    apply_gravity_compensation(d);
    data_.push_back(d);
  }
}

MujocoDynamics::~MujocoDynamics() {
  for (mjData* d : data_) mj_deleteData(d);
}

void MujocoDynamics::apply_gravity_compensation(mjData* d) const {
  mju_zero(d->xfrc_applied, 6 * model_->nbody);
  if (!gravity_compensation_) return;
  for (int b = 1; b < model_->nbody; ++b) {
    for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * b + k] = -model_->body_mass[b] * model_->opt.gravity[k];
  }
}

Eigen::VectorXd MujocoDynamics::clamp_ctrl(const Eigen::VectorXd& ctrl) const {
  Eigen::VectorXd c = ctrl;
  for (int i = 0; i < nu_; ++i) {
    if (model_->actuator_ctrllimited[i]) {
      c[i] = std::min(std::max(c[i], model_->actuator_ctrlrange[2 * i]), model_->actuator_ctrlrange[2 * i + 1]);
    }
  }
  return c;
}

Eigen::VectorXd MujocoDynamics::state_of(const mjData* d) const {
  Eigen::VectorXd x(state_dim());
  for (int i = 0; i < nq_; ++i) x[i] = d->qpos[i];
  for (int i = 0; i < nv_; ++i) x[nq_ + i] = d->qvel[i];
  for (int i = 0; i < nu_; ++i) x[nq_ + nv_ + i] = d->ctrl[i];
  return x;
}

void MujocoDynamics::set_state(mjData* d, const Eigen::VectorXd& x) const {
  for (int i = 0; i < nq_; ++i) d->qpos[i] = x[i];
  for (int i = 0; i < nv_; ++i) d->qvel[i] = x[nq_ + i];
  for (int i = 0; i < nu_; ++i) d->ctrl[i] = x[nq_ + nv_ + i];
  mju_zero(d->qacc_warmstart, nv_);
  mju_zero(d->qfrc_applied, nv_);
  d->time = 0;
}

void MujocoDynamics::check_state(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const {
  if (x.size() != state_dim() || u.size() != control_dim()) {
    throw std::invalid_argument("MujocoDynamics: x must have " + std::to_string(state_dim()) +
                                " entries and u " + std::to_string(control_dim()) + "; got " +
                                std::to_string(x.size()) + " and " + std::to_string(u.size()));
  }
}

bool MujocoDynamics::unstable(const mjData* d, int badqacc_before) const {
  if (d->warning[mjWARN_BADQACC].number != badqacc_before) return true;  // MuJoCo reset the data
  for (int i = 0; i < nq_; ++i) if (!std::isfinite(d->qpos[i])) return true;
  for (int i = 0; i < nv_; ++i) if (!std::isfinite(d->qvel[i])) return true;
  return false;
}

bool MujocoDynamics::step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& x_next,
                          int worker) const {
  check_state(x, u);
  if (!x.allFinite() || !u.allFinite()) return false;
  mjData* d = data_.at(worker);
  Eigen::VectorXd xs = x;
  xs.tail(nu_) = clamp_ctrl(x.tail(nu_) + u);
  set_state(d, xs);
  const int bad = d->warning[mjWARN_BADQACC].number;
  for (int s = 0; s < settings_.substeps; ++s) {
    mj_step(model_, d);
    if (unstable(d, bad)) return false;
  }
  x_next = state_of(d);
  return true;
}

bool MujocoDynamics::linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                               const FiniteDifferenceSettings& fd, Eigen::MatrixXd& A, Eigen::MatrixXd& B,
                               int worker) const {
  if (!settings_.use_transition_fd) return Dynamics::linearize(x, u, fd, A, B, worker);
  check_state(x, u);
  if (!x.allFinite() || !u.allFinite()) return false;
  const int n = 2 * nv_;  // MuJoCo's tangent state (dq, dv); nq == nv here
  mjData* d = data_.at(worker);
  const Eigen::VectorXd c_raw = x.tail(nu_) + u;
  Eigen::VectorXd xs = x;
  xs.tail(nu_) = clamp_ctrl(c_raw);
  set_state(d, xs);
  const int bad = d->warning[mjWARN_BADQACC].number;

  // Row-major scratch: mjd_transitionFD writes C-order (row-major) matrices.
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMat As(n, n), Bs(n, nu_);
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n);  // d(q,v)_s / d(q,v)_0
  Eigen::MatrixXd Gam = Eigen::MatrixXd::Zero(n, nu_);    // d(q,v)_s / d ctrl
  const int centered = fd.mode == FiniteDifferenceMode::kCentral;
  for (int s = 0; s < settings_.substeps; ++s) {
    // Derivatives at the current substep state; d comes back unchanged (warm start included) ...
    mjd_transitionFD(model_, d, fd.epsilon, centered, As.data(), Bs.data(), nullptr, nullptr);
    Phi = As * Phi;
    Gam = As * Gam + Bs;
    // ... and the nominal step then advances it exactly as the perturbed ones were measured from.
    mj_step(model_, d);
    if (unstable(d, bad)) return false;
  }
  // The held target: ctrl' = clamp(ctrl + u), so its derivative is 1 inside the range, 0 when clamped.
  Eigen::VectorXd dclamp(nu_);
  for (int i = 0; i < nu_; ++i) dclamp[i] = (c_raw[i] == xs[nq_ + nv_ + i]) ? 1.0 : 0.0;
  const Eigen::MatrixXd G = Gam * dclamp.asDiagonal();
  A.setZero(state_dim(), state_dim());
  B.setZero(state_dim(), nu_);
  A.topLeftCorner(n, n) = Phi;
  A.topRightCorner(n, nu_) = G;
  A.bottomRightCorner(nu_, nu_) = dclamp.asDiagonal();
  B.topRows(n) = G;
  B.bottomRows(nu_) = dclamp.asDiagonal();
  return A.allFinite() && B.allFinite();
}

}  // namespace baxter::control
