#include "control/swipe/cost.h"
#include "control/mujoco/model_data.h"
#include "control/mujoco/skew.h"
#include "sim/contact_force.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace baxter::control {
namespace {

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

// One-sided quadratic penalty w * max(0, v - hi)^2 + w * max(0, lo - v)^2 with derivatives.
double hinge(double v, double lo, double hi, double w, double* grad, double* hess) {
  double r = 0;
  if (v > hi) r = v - hi;
  else if (v < lo) r = v - lo;
  if (grad) *grad += 2 * w * r;
  if (hess && r != 0) *hess += 2 * w;
  return w * r * r;
}

}  // namespace

SwipeCost::SwipeCost(const mjModel* model, int workers, SwipeReference reference,
                     std::vector<Eigen::VectorXd> posture, SwipeCostSettings settings)
    : model_(model), reference_(std::move(reference)), posture_(std::move(posture)), settings_(std::move(settings)) {
  if (!model) throw std::invalid_argument("SwipeCost: model is null");
  if (workers < 1) throw std::invalid_argument("SwipeCost: workers must be >= 1");
  nq_ = model->nq;
  nv_ = model->nv;
  nu_ = model->nu;
  if (nq_ != nv_ || nu_ != nq_) {
    throw std::invalid_argument("SwipeCost: expects one position servo per hinge joint (nq == nv == nu)");
  }
  const size_t knots = reference_.tip.size();
  if (knots < 2 || reference_.phase.size() != knots) throw std::invalid_argument("SwipeCost: empty reference");
  if (posture_.size() != knots) {
    throw std::invalid_argument("SwipeCost: posture must have one joint vector per reference knot");
  }
  for (const auto& q : posture_) {
    if (q.size() != nq_) throw std::invalid_argument("SwipeCost: posture vectors must have nq entries");
  }
  auto id = [&](int type, const std::string& name, const char* what) {
    const int i = mj_name2id(model, type, name.c_str());
    if (i < 0) throw std::invalid_argument(std::string("SwipeCost: the model has no ") + what + " '" + name + "'");
    return i;
  };
  tip_body_ = id(mjOBJ_BODY, settings_.tip_body, "body");
  tip_geom_ = id(mjOBJ_GEOM, settings_.tip_geom, "geom");
  screen_geom_ = id(mjOBJ_GEOM, settings_.screen_geom, "geom");
  joint_limits(model, settings_.limit_margin, lower_, upper_);
  data_ = make_worker_data(model, workers, "SwipeCost");
}

SwipeCost::~SwipeCost() {
  for (mjData* d : data_) mj_deleteData(d);
}

bool SwipeCost::touching_knot(int t) const { return reference_.phase.at(t) == SwipePhase::kContact; }

void SwipeCost::kinematics(const Eigen::VectorXd& x, int worker, bool jacobians, Kinematics& k) const {
  mjData* d = data_.at(worker);
  for (int i = 0; i < nq_; ++i) d->qpos[i] = x[i];
  mj_kinematics(model_, d);
  mj_comPos(model_, d);
  k.p = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * tip_body_);
  const mjtNum* R = d->xmat + 9 * tip_body_;
  k.axis = Eigen::Vector3d(R[2], R[5], R[8]);  // the stylus points along its body z
  if (jacobians) {
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, nv_), jr(3, nv_);
    mj_jacBody(model_, d, jp.data(), jr.data(), tip_body_);
    k.Jp = jp;
    k.Jaxis = -skew(k.axis) * jr;  // d axis/dt = omega x axis
  }
}

double SwipeCost::force_at(const Eigen::VectorXd& x, mjData* d) const {
  for (int i = 0; i < nq_; ++i) d->qpos[i] = x[i];
  for (int i = 0; i < nv_; ++i) d->qvel[i] = x[nq_ + i];
  for (int i = 0; i < nu_; ++i) d->ctrl[i] = x[nq_ + nv_ + i];
  mju_zero(d->qacc_warmstart, nv_);  // the same solver start every time: a pure function of x
  mj_forward(model_, d);
  return sim::pair_force(model_, d, tip_geom_, screen_geom_);
}

void SwipeCost::servo_torque(const Eigen::VectorXd& x, Eigen::VectorXd& tau, Eigen::VectorXd& dq,
                             Eigen::VectorXd& dv, Eigen::VectorXd& dt) const {
  // Affine position servos: tau = gain * ctrl + b1 * q + b2 * qdot, clamped to the force range.
  for (int i = 0; i < nu_; ++i) {
    const int j = model_->actuator_trnid[2 * i];
    const int qa = model_->jnt_qposadr[j], va = model_->jnt_dofadr[j];
    const double gain = model_->actuator_gainprm[mjNGAIN * i];
    const double b1 = model_->actuator_biasprm[mjNBIAS * i + 1], b2 = model_->actuator_biasprm[mjNBIAS * i + 2];
    double ctrl = x[nq_ + nv_ + i];
    if (model_->actuator_ctrllimited[i]) {
      ctrl = std::clamp(ctrl, model_->actuator_ctrlrange[2 * i], model_->actuator_ctrlrange[2 * i + 1]);
    }
    tau[i] = gain * ctrl + b1 * x[qa] + b2 * x[nq_ + va];
    dq[i] = b1;
    dv[i] = b2;
    dt[i] = gain;
    if (model_->actuator_forcelimited[i]) {
      const double lo = model_->actuator_forcerange[2 * i], hi = model_->actuator_forcerange[2 * i + 1];
      if (tau[i] < lo || tau[i] > hi) {
        tau[i] = std::clamp(tau[i], lo, hi);
        dq[i] = dv[i] = dt[i] = 0;
      }
    }
    // What reaches the tip is the servo torque less the joint's own viscous damping.
    tau[i] -= model_->dof_damping[va] * x[nq_ + va];
    dv[i] -= model_->dof_damping[va];
  }
}

Eigen::Vector3d SwipeCost::tip_position(const Eigen::VectorXd& x, int worker) const {
  Kinematics k;
  kinematics(x, worker, false, k);
  return k.p;
}

Eigen::MatrixXd SwipeCost::tip_jacobian(const Eigen::VectorXd& x, int worker) const {
  Kinematics k;
  kinematics(x, worker, true, k);
  return k.Jp;
}

double SwipeCost::contact_force(const Eigen::VectorXd& x, int worker) const {
  return force_at(x, data_.at(worker));
}

double SwipeCost::evaluate(int t, bool terminal, const Eigen::VectorXd& x, const Eigen::VectorXd* u, int worker,
                           CostDerivatives* out, double* terms) const {
  const SwipeCostWeights& w = settings_.weights;
  const bool deriv = out != nullptr;
  const sim::ScreenFrame& screen = reference_.screen;
  const Eigen::Vector3d& n = screen.normal;
  const int iq = 0, iv = nq_, it = nq_ + nv_;
  Kinematics k;
  // The touching terms need the tip Jacobian even for a value: one kinematics pass for both.
  const bool touching_knot = !terminal && reference_.phase[t] == SwipePhase::kContact;
  kinematics(x, worker, deriv || touching_knot, k);
  double c = 0;
  auto add = [&c, terms](Term term, double value) {
    c += value;
    if (terms) terms[static_cast<int>(term)] += value;
  };

  // Tip tracking.
  const SwipePhase phase = reference_.phase[t];
  const bool touching = !terminal && phase == SwipePhase::kContact;
  Eigen::Matrix3d W;
  double ramp = 1;  // 0 -> 1 over the approach's last fifth: the hover point and tool axis are met there
  if (phase == SwipePhase::kApproach && !terminal) {
    const int kh = reference_.waypoints[0].knot;
    ramp = smoothstep((t - 0.8 * kh) / (0.2 * kh));
  }
  if (terminal) {
    W = w.terminal * Eigen::Matrix3d::Identity();
  } else if (touching) {
    W = w.contact_plane * (Eigen::Matrix3d::Identity() - n * n.transpose()) + w.contact_normal * n * n.transpose();
  } else if (phase == SwipePhase::kApproach) {
    W = (w.approach + ramp * (w.track - w.approach)) * Eigen::Matrix3d::Identity();
  } else {
    W = w.track * Eigen::Matrix3d::Identity();
  }
  const Eigen::Vector3d e = k.p - reference_.tip[t];
  add(Term::k_tracking, e.dot(W * e));
  if (deriv) {
    out->lx.segment(iq, nq_) += 2 * k.Jp.transpose() * (W * e);
    out->lxx.block(iq, iq, nq_, nq_) += 2 * k.Jp.transpose() * W * k.Jp;
  }

  // Stylus perpendicular to the glass (pointing into it).
  // On the approach the axis may still be turning from the start pose's: 2 % of the weight there.
  const Eigen::Vector3d ea = k.axis + n;
  const double wa = w.axis * (0.02 + 0.98 * ramp);
  add(Term::k_axis, wa * ea.squaredNorm());
  if (deriv) {
    out->lx.segment(iq, nq_) += 2 * wa * k.Jaxis.transpose() * ea;
    out->lxx.block(iq, iq, nq_, nq_) += 2 * wa * k.Jaxis.transpose() * k.Jaxis;
  }

  // Joint velocity: a little damping everywhere, rest at the end, and a barrier past the limit.
  const double wv = terminal ? w.terminal_velocity : w.velocity;
  const auto qd = x.segment(iv, nv_);
  add(Term::k_velocity, wv * qd.squaredNorm());
  if (deriv) {
    out->lx.segment(iv, nv_) += 2 * wv * qd;
    out->lxx.diagonal().segment(iv, nv_).array() += 2 * wv;
  }
  const double vmax = settings_.max_joint_velocity;
  for (int i = 0; i < nv_; ++i) {
    double* g = deriv ? &out->lx[iv + i] : nullptr;
    double* h = deriv ? &out->lxx(iv + i, iv + i) : nullptr;
    add(Term::k_joint_velocity, hinge(qd[i], -vmax, vmax, w.joint_velocity, g, h));
  }

  // Posture prior and joint-limit barriers on q and on the servo targets.
  const Eigen::VectorXd dq = x.segment(iq, nq_) - posture_[t];
  add(Term::k_posture, w.posture * dq.squaredNorm());
  if (deriv) {
    out->lx.segment(iq, nq_) += 2 * w.posture * dq;
    out->lxx.diagonal().segment(iq, nq_).array() += 2 * w.posture;
  }
  for (int base : {iq, it}) {
    for (int i = 0; i < nq_; ++i) {
      double* g = deriv ? &out->lx[base + i] : nullptr;
      double* h = deriv ? &out->lxx(base + i, base + i) : nullptr;
      add(Term::k_joint_limit, hinge(x[base + i], lower_[i], upper_[i], w.joint_limit, g, h));
    }
  }

  // Control effort R u (increments of the servo targets).
  if (u) {
    add(Term::k_effort, w.effort * u->squaredNorm());
    if (deriv) {
      out->lu += 2 * w.effort * *u;
      out->luu.diagonal().array() += 2 * w.effort;
    }
  }

  // Height above the glass: clearance away from the swipe itself.
  const double height = n.dot(k.p - screen.center);
  const bool needs_clearance = terminal || phase == SwipePhase::kApproach || phase == SwipePhase::kHold;
  if (needs_clearance && height < settings_.clearance_height) {
    const double r = settings_.clearance_height - height;
    add(Term::k_clearance, w.clearance * r * r);
    if (deriv) {
      const Eigen::RowVectorXd dh = n.transpose() * k.Jp;  // d height / dq
      out->lx.segment(iq, nq_) += -2 * w.clearance * r * dh.transpose();
      out->lxx.block(iq, iq, nq_, nq_) += 2 * w.clearance * dh.transpose() * dh;
    }
  }

  // While touching: at least min_penetration into the glass (see SwipeCostSettings).
  if (touching && height > -settings_.min_penetration) {
    const double r = height + settings_.min_penetration;
    add(Term::k_penetration, w.penetration * r * r);
    if (deriv) {
      const Eigen::RowVectorXd dh = n.transpose() * k.Jp;
      out->lx.segment(iq, nq_) += 2 * w.penetration * r * dh.transpose();
      out->lxx.block(iq, iq, nq_, nq_) += 2 * w.penetration * dh.transpose() * dh;
    }
  }

  // On the glass: damp the tip's speed along the normal (hopping on the stiff glass ends touches).
  if (touching) {
    const Eigen::RowVectorXd Jn = n.transpose() * k.Jp;
    const double vn = Jn.dot(qd);
    add(Term::k_normal_velocity, w.contact_normal_velocity * vn * vn);
    if (deriv) {
      out->lx.segment(iv, nv_) += 2 * w.contact_normal_velocity * vn * Jn.transpose();
      out->lxx.block(iv, iv, nv_, nv_) += 2 * w.contact_normal_velocity * Jn.transpose() * Jn;
    }
  }

  // Normal force while touching, in its band. The contact force itself is a poor thing to optimize
  // on knot samples: it needs the constraint solver, and on this stiff glass it is nearly
  // discontinuous in the state (it carries the push at micron penetrations and vanishes at zero
  // distance). What sets it is the servos' push through the tip; quasi-statically (gravity
  // compensated) tau + J^T F = 0, so F_n = -n^T (J J^T)^-1 J tau: smooth, and cheap to differentiate.
  if (touching) {
    const Eigen::MatrixXd& Jp = k.Jp;
    Eigen::VectorXd tau(nu_), dq_(nu_), dv_(nu_), dt_(nu_);
    servo_torque(x, tau, dq_, dv_, dt_);
    const Eigen::Matrix3d M = Jp * Jp.transpose() + 1e-9 * Eigen::Matrix3d::Identity();
    const Eigen::VectorXd wvec = -Jp.transpose() * M.ldlt().solve(n);  // F_n = wvec . tau
    const double fn = wvec.dot(tau);
    double r = 0;
    if (fn > settings_.force_max) r = fn - settings_.force_max;
    else if (fn < settings_.force_min) r = fn - settings_.force_min;
    add(Term::k_force_band, w.force_band * r * r);
    if (deriv && r != 0) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
      g.segment(iq, nq_) = wvec.cwiseProduct(dq_);
      g.segment(iv, nv_) = wvec.cwiseProduct(dv_);
      g.segment(it, nu_) = wvec.cwiseProduct(dt_);
      out->lx += 2 * w.force_band * r * g;
      out->lxx += 2 * w.force_band * g * g.transpose();
    }
  }
  return c;
}

const char* SwipeCost::term_name(Term term) {
  static const char* names[] = {"tracking", "axis", "velocity", "joint_velocity", "posture", "joint_limit",
                                "effort", "clearance", "penetration", "normal_velocity", "force_band"};
  return names[static_cast<int>(term)];
}

std::array<double, SwipeCost::kTermCount> SwipeCost::breakdown(const std::vector<Eigen::VectorXd>& x,
                                                               const std::vector<Eigen::VectorXd>& u) const {
  std::array<double, kTermCount> terms{};
  const int N = static_cast<int>(u.size());
  for (int t = 0; t < N; ++t) evaluate(t, false, x.at(t), &u[t], 0, nullptr, terms.data());
  evaluate(N, true, x.at(N), nullptr, 0, nullptr, terms.data());
  return terms;
}

double SwipeCost::running(int t, const Eigen::VectorXd& x, const Eigen::VectorXd& u, int worker) const {
  return evaluate(t, false, x, &u, worker, nullptr);
}

double SwipeCost::terminal(const Eigen::VectorXd& x, int worker) const {
  return evaluate(static_cast<int>(reference_.tip.size()) - 1, true, x, nullptr, worker, nullptr);
}

void SwipeCost::running_derivatives(int t, const Eigen::VectorXd& x, const Eigen::VectorXd& u, CostDerivatives& out,
                                    int worker) const {
  evaluate(t, false, x, &u, worker, &out);
}

void SwipeCost::terminal_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& lx, Eigen::MatrixXd& lxx,
                                     int worker) const {
  CostDerivatives d;
  d.lx = Eigen::VectorXd::Zero(x.size());
  d.lxx = Eigen::MatrixXd::Zero(x.size(), x.size());
  evaluate(static_cast<int>(reference_.tip.size()) - 1, true, x, nullptr, worker, &d);
  lx = d.lx;
  lxx = d.lxx;
}

}  // namespace baxter::control
