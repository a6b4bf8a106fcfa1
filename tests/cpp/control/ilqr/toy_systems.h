// Small systems with known properties for testing the generic iLQR: linear (for the Riccati check),
// a torque-driven pendulum with an analytic Jacobian, a planar 2-link arm with a tip-tracking cost,
// and a system that blows up for large controls.
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "control/ilqr/cost.h"
#include "control/ilqr/dynamics.h"

namespace baxter::control::testing {

// x' = A x + B u with its exact Jacobians.
class LinearDynamics : public Dynamics {
 public:
  LinearDynamics(Eigen::MatrixXd A, Eigen::MatrixXd B) : A_(std::move(A)), B_(std::move(B)) {}
  int state_dim() const override { return static_cast<int>(A_.rows()); }
  int control_dim() const override { return static_cast<int>(B_.cols()); }
  bool step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& xn, int) const override {
    xn = A_ * x + B_ * u;
    return true;
  }
  bool linearize(const Eigen::VectorXd&, const Eigen::VectorXd&, const FiniteDifferenceSettings&,
                 Eigen::MatrixXd& A, Eigen::MatrixXd& B, int) const override {
    A = A_;
    B = B_;
    return true;
  }
  Eigen::MatrixXd A_, B_;
};

// 0.5 (x-xr)^T Q (x-xr) + 0.5 u^T R u per knot, 0.5 (x-xr)^T Qf (x-xr) at the end.
class QuadraticCost : public Cost {
 public:
  QuadraticCost(Eigen::MatrixXd Q, Eigen::MatrixXd R, Eigen::MatrixXd Qf, Eigen::VectorXd x_ref)
      : Q_(std::move(Q)), R_(std::move(R)), Qf_(std::move(Qf)), xr_(std::move(x_ref)) {}
  double running(int, const Eigen::VectorXd& x, const Eigen::VectorXd& u, int) const override {
    const Eigen::VectorXd e = x - xr_;
    return 0.5 * e.dot(Q_ * e) + 0.5 * u.dot(R_ * u);
  }
  double terminal(const Eigen::VectorXd& x, int) const override {
    const Eigen::VectorXd e = x - xr_;
    return 0.5 * e.dot(Qf_ * e);
  }
  void running_derivatives(int, const Eigen::VectorXd& x, const Eigen::VectorXd& u, CostDerivatives& d,
                           int) const override {
    d.lx = Q_ * (x - xr_);
    d.lu = R_ * u;
    d.lxx = Q_;
    d.luu = R_;
  }
  void terminal_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& lx, Eigen::MatrixXd& lxx,
                            int) const override {
    lx = Qf_ * (x - xr_);
    lxx = Qf_;
  }
  Eigen::MatrixXd Q_, R_, Qf_;
  Eigen::VectorXd xr_;
};

// Pendulum, x = (theta, omega), u = torque, semi-implicit Euler with dt. theta = 0 hangs down.
class Pendulum : public Dynamics {
 public:
  explicit Pendulum(double dt = 0.02) : dt_(dt) {}
  int state_dim() const override { return 2; }
  int control_dim() const override { return 1; }
  bool step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& xn, int) const override {
    const double w = x[1] + dt_ * (-g_ * std::sin(x[0]) - b_ * x[1] + u[0]);
    xn.resize(2);
    xn << x[0] + dt_ * w, w;
    return true;
  }
  void analytic(const Eigen::VectorXd& x, Eigen::MatrixXd& A, Eigen::MatrixXd& B) const {
    const double dw_dth = -dt_ * g_ * std::cos(x[0]);
    const double dw_dw = 1 - dt_ * b_;
    A.resize(2, 2);
    A << 1 + dt_ * dw_dth, dt_ * dw_dw, dw_dth, dw_dw;
    B.resize(2, 1);
    B << dt_ * dt_, dt_;
  }
  double dt_, g_ = 9.81, b_ = 0.1;
};

// Planar 2-link arm, x = (q1, q2, dq1, dq2), u = joint torques; unit masses at the link ends,
// unit lengths, no gravity; semi-implicit Euler. Its mass matrix couples the joints nonlinearly.
class TwoLinkArm : public Dynamics {
 public:
  int state_dim() const override { return 4; }
  int control_dim() const override { return 2; }
  bool step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& xn, int) const override {
    const double c2 = std::cos(x[1]), s2 = std::sin(x[1]);
    Eigen::Matrix2d M;
    M << 3 + 2 * c2, 1 + c2, 1 + c2, 1;
    Eigen::Vector2d h(-s2 * (2 * x[2] * x[3] + x[3] * x[3]), s2 * x[2] * x[2]);
    const Eigen::Vector2d qdd = M.ldlt().solve(u.head<2>() - h - 0.05 * x.tail<2>());
    xn.resize(4);
    xn.tail<2>() = x.tail<2>() + dt * qdd;
    xn.head<2>() = x.head<2>() + dt * xn.tail<2>();
    return true;
  }
  static Eigen::Vector2d tip(const Eigen::VectorXd& x) {
    return {std::cos(x[0]) + std::cos(x[0] + x[1]), std::sin(x[0]) + std::sin(x[0] + x[1])};
  }
  double dt = 0.01;
};

// Tip-tracking cost for TwoLinkArm: w |tip(q) - target|^2 + r |u|^2, Gauss-Newton Hessian.
class TipTargetCost : public Cost {
 public:
  explicit TipTargetCost(Eigen::Vector2d target) : target_(target) {}
  static Eigen::Matrix<double, 2, 4> jac(const Eigen::VectorXd& x) {
    Eigen::Matrix<double, 2, 4> J = Eigen::Matrix<double, 2, 4>::Zero();
    J(0, 0) = -std::sin(x[0]) - std::sin(x[0] + x[1]);
    J(0, 1) = -std::sin(x[0] + x[1]);
    J(1, 0) = std::cos(x[0]) + std::cos(x[0] + x[1]);
    J(1, 1) = std::cos(x[0] + x[1]);
    return J;
  }
  double running(int, const Eigen::VectorXd& x, const Eigen::VectorXd& u, int) const override {
    return w * (TwoLinkArm::tip(x) - target_).squaredNorm() + r * u.squaredNorm() +
           v * x.tail<2>().squaredNorm();
  }
  double terminal(const Eigen::VectorXd& x, int) const override {
    return 10 * w * (TwoLinkArm::tip(x) - target_).squaredNorm() + 10 * v * x.tail<2>().squaredNorm();
  }
  void running_derivatives(int, const Eigen::VectorXd& x, const Eigen::VectorXd& u, CostDerivatives& d,
                           int) const override {
    const auto J = jac(x);
    const Eigen::Vector2d e = TwoLinkArm::tip(x) - target_;
    d.lx = 2 * w * J.transpose() * e;
    d.lxx = 2 * w * J.transpose() * J;
    d.lx.tail<2>() += 2 * v * x.tail<2>();
    d.lxx.diagonal().tail<2>().array() += 2 * v;
    d.lu = 2 * r * u;
    d.luu = 2 * r * Eigen::MatrixXd::Identity(2, 2);
  }
  void terminal_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& lx, Eigen::MatrixXd& lxx,
                            int) const override {
    const auto J = jac(x);
    const Eigen::Vector2d e = TwoLinkArm::tip(x) - target_;
    lx = 20 * w * J.transpose() * e;
    lxx = 20 * w * J.transpose() * J;
    lx.tail<2>() += 20 * v * x.tail<2>();
    lxx.diagonal().tail<2>().array() += 20 * v;
  }
  Eigen::Vector2d target_;
  double w = 1.0, r = 1e-4, v = 1e-3;
};

// x' = x + u while |u| < 1; beyond it the step "explodes" (NaN) — a stand-in for a simulator that
// goes unstable. The quadratic cost pulls x to 5, so a full Newton step asks for |u| >> 1.
class ExplodingIntegrator : public Dynamics {
 public:
  explicit ExplodingIntegrator(bool report_failure) : report_failure_(report_failure) {}
  int state_dim() const override { return 1; }
  int control_dim() const override { return 1; }
  bool step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& xn, int) const override {
    xn = x + u;
    if (std::abs(u[0]) > 1.0) {
      if (report_failure_) return false;
      xn[0] = std::nan("");
    }
    return true;
  }
  bool report_failure_;
};

}  // namespace baxter::control::testing
