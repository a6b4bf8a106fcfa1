#include "control/mujoco/mujoco_dynamics.h"

#include "control/mujoco/model_data.h"
#include "sim/gravity_compensation.h"
#include "sim/mujoco_errors.h"

#include <algorithm>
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
  sim::install_mujoco_handlers();
  sim::install_gravity_compensation();
  data_ = make_worker_data(model, workers, "MujocoDynamics");
  kin_qpos_.assign(workers, std::vector<mjtNum>(nq_, 0));
  kin_valid_.assign(workers, 0);
  steps_.assign(workers, 0);
  gated_steps_.assign(workers, 0);
  pairs_only_steps_.assign(workers, 0);
  if (settings_.gate_contacts && !(model->opt.disableflags & mjDSBL_CONTACT)) {
    auto gate = std::make_unique<ContactGate>(model);
    if (gate->usable() && gate->num_pairs() > 0) {
      contact_free_.reset(mj_copyModel(nullptr, model));
      if (!contact_free_) throw std::runtime_error("MujocoDynamics: mj_copyModel failed");
      contact_free_->opt.disableflags |= mjDSBL_CONTACT;
      if (model->npair > 0) {
        pairs_only_.reset(mj_copyModel(nullptr, model));
        if (!pairs_only_) throw std::runtime_error("MujocoDynamics: mj_copyModel failed");
        for (int g = 0; g < model->ngeom; ++g) pairs_only_->geom_contype[g] = pairs_only_->geom_conaffinity[g] = 0;
      }
      gate_ = std::move(gate);
    }
  }
}

const mjModel* MujocoDynamics::step_model(int worker) const {
  steps_[worker] += 1;
  if (!gate_ || !kin_valid_[worker]) return model_;
  const mjData* d = data_[worker];
  switch (gate_->possible(d, d->qpos, kin_qpos_[worker].data())) {
    case ContactGate::Possible::kNone:
      gated_steps_[worker] += 1;
      return contact_free_.get();
    case ContactGate::Possible::kExplicitPairs:
      if (!pairs_only_) return model_;
      pairs_only_steps_[worker] += 1;
      return pairs_only_.get();
    case ContactGate::Possible::kAny:
      break;
  }
  return model_;
}

bool MujocoDynamics::warned(int worker) const {
  const mjData* d = data_[worker];
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number > 0) {
      kin_valid_[worker] = 0;  // MuJoCo may have reset the data: its poses are no longer kin_qpos's
      return true;
    }
  }
  return false;
}

void MujocoDynamics::record_kinematics(int worker) const {
  const mjData* d = data_[worker];
  std::copy(d->qpos, d->qpos + nq_, kin_qpos_[worker].begin());
  kin_valid_[worker] = 1;
}

bool MujocoDynamics::gravity_compensation() const { return sim::wants_gravity_compensation(model_); }

MujocoDynamics::~MujocoDynamics() {
  for (mjData* d : data_) mj_deleteData(d);
}

Eigen::VectorXd clamp_ctrl(const mjModel* model, const Eigen::VectorXd& ctrl) {
  Eigen::VectorXd c = ctrl;
  for (int i = 0; i < model->nu; ++i) {
    if (model->actuator_ctrllimited[i]) {
      c[i] = std::min(std::max(c[i], model->actuator_ctrlrange[2 * i]), model->actuator_ctrlrange[2 * i + 1]);
    }
  }
  return c;
}

Eigen::VectorXd knot_ctrl(const mjModel* model, const Eigen::VectorXd& c0, const Eigen::VectorXd& u, int s,
                          int substeps, bool ramp) {
  const double f = ramp ? static_cast<double>(s + 1) / substeps : 1.0;
  return clamp_ctrl(model, c0 + f * u);
}

Eigen::VectorXd MujocoDynamics::clamp_ctrl(const Eigen::VectorXd& ctrl) const {
  return control::clamp_ctrl(model_, ctrl);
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

Eigen::VectorXd MujocoDynamics::substep_ctrl(const Eigen::VectorXd& c0, const Eigen::VectorXd& u, int s) const {
  return knot_ctrl(model_, c0, u, s, settings_.substeps, settings_.ramp_ctrl);
}

bool MujocoDynamics::step_substeps(int worker, const Eigen::VectorXd& c0, const Eigen::VectorXd& u,
                                   const FiniteDifferenceSettings* fd, Eigen::MatrixXd* Phi, Eigen::MatrixXd* Gc,
                                   Eigen::MatrixXd* Gu) const {
  const int n = 2 * nv_;  // MuJoCo's tangent state (dq, dv); nq == nv here
  const bool differentiate = fd != nullptr;
  // mjd_transitionFD writes C-order (row-major) matrices.
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMat As, Bs;
  if (differentiate) {
    As.resize(n, n);
    Bs.resize(n, nu_);
    Phi->setIdentity(n, n);
    Gc->setZero(n, nu_);
    Gu->setZero(n, nu_);
  }
  mjData* d = data_.at(worker);
  sim::clear_warnings(d);
  const mjtNum eps = fd ? fd->epsilon : 0;
  const mjtByte centered = fd && fd->mode == FiniteDifferenceMode::kCentral;
  const int S = settings_.substeps;
  const int linearized = std::max(1, std::min(S, settings_.linearized_substeps));
  for (int s = 0; s < S; ++s) {
    const Eigen::VectorXd c = substep_ctrl(c0, u, s);
    for (int i = 0; i < nu_; ++i) d->ctrl[i] = c[i];
    const bool fd_here = differentiate && s < linearized;
    // Linearizing, the nominal advances only as far as the last substep with its own
    // mjd_transitionFD needs: the later substeps reuse its (A_s, B_s), and the knot's end state is
    // not part of (A, B).
    const bool advance = !differentiate || s + 1 < linearized;
    mjtNum* a = As.data();
    mjtNum* b = Bs.data();
    if (fd_here || advance) {
      if (fd_here && gate_ && !kin_valid_[worker]) {
        // The finite differences start from a state set from outside: its poses decide the gate.
        mj_kinematics(model_, d);
        record_kinematics(worker);
      }
      const mjModel* m = step_model(worker);
      // mjd_transitionFD's last perturbation leaves poses of another qpos; a plain step's are its own.
      if (fd_here) kin_valid_[worker] = 0;
      if (advance) record_kinematics(worker);
      try {
        sim::call_guarded("mj_step", [m, d, fd_here, advance, eps, centered, a, b] {
          // Derivatives at this substep's state; d comes back unchanged (warm start included), so the
          // nominal step below advances exactly the state the perturbations were measured from.
          if (fd_here) mjd_transitionFD(m, d, eps, centered, a, b, nullptr, nullptr);
          if (advance) mj_step(m, d);
        });
      } catch (const sim::MujocoError&) {
        kin_valid_[worker] = 0;
        return false;
      }
    }
    if (differentiate) {
      // The substep's ctrl = clamp(c0 + f u): d/dc0 = D, d/du = f D (D = 1 where not clamped).
      const double f = settings_.ramp_ctrl ? static_cast<double>(s + 1) / S : 1.0;
      const Eigen::VectorXd raw = c0 + f * u;
      Eigen::VectorXd D(nu_);
      for (int i = 0; i < nu_; ++i) D[i] = raw[i] == c[i] ? 1.0 : 0.0;
      const Eigen::MatrixXd BD = Bs * D.asDiagonal();
      *Phi = As * *Phi;
      *Gc = As * *Gc + BD;
      *Gu = As * *Gu + f * BD;
    }
    if (warned(worker)) return false;
    for (int i = 0; i < nq_; ++i) if (!std::isfinite(d->qpos[i])) return false;
    for (int i = 0; i < nv_; ++i) if (!std::isfinite(d->qvel[i])) return false;
  }
  return true;
}

bool MujocoDynamics::simulate(const Eigen::VectorXd& x0, const std::vector<Eigen::VectorXd>& u,
                              const std::function<void(int, int, const mjData*)>& observe, int worker) const {
  check_state(x0, u.empty() ? Eigen::VectorXd::Zero(nu_) : u[0]);
  mjData* d = data_.at(worker);
  set_state(d, x0);
  for (int t = 0; t < static_cast<int>(u.size()); ++t) {
    check_state(x0, u[t]);
    // Each knot starts from a zero warm start, exactly as step() does.
    mju_zero(d->qacc_warmstart, nv_);
    const Eigen::VectorXd c0 = Eigen::Map<const Eigen::VectorXd>(d->ctrl, nu_);
    sim::clear_warnings(d);
    for (int s = 0; s < settings_.substeps; ++s) {
      const Eigen::VectorXd c = substep_ctrl(c0, u[t], s);
      for (int i = 0; i < nu_; ++i) d->ctrl[i] = c[i];
      const mjModel* m = step_model(worker);
      record_kinematics(worker);
      try {
        sim::call_guarded("mj_step", [m, d] { mj_step(m, d); });
      } catch (const sim::MujocoError&) {
        kin_valid_[worker] = 0;
        return false;
      }
      if (warned(worker)) return false;
      observe(t, s, d);
    }
  }
  return true;
}

bool MujocoDynamics::step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& x_next,
                          int worker) const {
  check_state(x, u);
  if (!x.allFinite() || !u.allFinite()) return false;
  mjData* d = data_.at(worker);
  set_state(d, x);
  if (!step_substeps(worker, x.tail(nu_), u, nullptr, nullptr, nullptr, nullptr)) return false;
  x_next = state_of(d);  // ctrl = the last substep's target = clamp(ctrl + u)
  return true;
}

bool MujocoDynamics::linearize(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                               const FiniteDifferenceSettings& fd, Eigen::MatrixXd& A, Eigen::MatrixXd& B,
                               int worker) const {
  if (!settings_.use_transition_fd) return Dynamics::linearize(x, u, fd, A, B, worker);
  check_state(x, u);
  if (!x.allFinite() || !u.allFinite()) return false;
  const int n = 2 * nv_;
  mjData* d = data_.at(worker);
  set_state(d, x);
  Eigen::MatrixXd Phi, Gc, Gu;
  if (!step_substeps(worker, x.tail(nu_), u, &fd, &Phi, &Gc, &Gu)) return false;
  // The carried target ctrl' = clamp(ctrl + u): derivative 1 inside the range, 0 when clamped.
  const Eigen::VectorXd raw = x.tail(nu_) + u;
  const Eigen::VectorXd end = clamp_ctrl(raw);
  Eigen::VectorXd D(nu_);
  for (int i = 0; i < nu_; ++i) D[i] = raw[i] == end[i] ? 1.0 : 0.0;
  A.setZero(state_dim(), state_dim());
  B.setZero(state_dim(), nu_);
  A.topLeftCorner(n, n) = Phi;
  A.topRightCorner(n, nu_) = Gc;
  A.bottomRightCorner(nu_, nu_) = D.asDiagonal();
  B.topRows(n) = Gu;
  B.bottomRows(nu_) = D.asDiagonal();
  return A.allFinite() && B.allFinite();
}

}  // namespace baxter::control
