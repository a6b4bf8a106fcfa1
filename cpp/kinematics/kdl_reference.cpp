#include "kinematics/kdl_reference.h"

#include <stdexcept>

namespace baxter::kinematics {
namespace {

Eigen::Matrix4d to_matrix(const KDL::Frame& f) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = f.M(r, c);
    m(r, 3) = f.p(r);
  }
  return m;
}

KDL::Frame to_frame(const Eigen::Matrix4d& m) {
  return KDL::Frame(KDL::Rotation(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0),
                                  m(2, 1), m(2, 2)),
                    KDL::Vector(m(0, 3), m(1, 3), m(2, 3)));
}

void check_size(const Eigen::Ref<const Eigen::VectorXd>& q, int dof) {
  if (q.size() != dof) {
    throw std::invalid_argument("joint vector has " + std::to_string(q.size()) +
                                " entries, expected " + std::to_string(dof));
  }
}

}  // namespace

KdlReference::KdlReference(const Arm& arm, double ik_eps)
    : arm_(arm),
      chain_(arm.kdl_chain()),
      fk_solver_(chain_),
      jac_solver_(chain_),
      q_(chain_.getNrOfJoints()),
      q_out_(chain_.getNrOfJoints()),
      jac_(chain_.getNrOfJoints()) {
  // Weights as our solver's default (0.2 m per rad).
  Eigen::Matrix<double, 6, 1> L;
  L << 1, 1, 1, 0.2, 0.2, 0.2;
  ik_solver_ = std::make_unique<KDL::ChainIkSolverPos_LMA>(chain_, L, ik_eps, 500, 1e-15);
}

Eigen::Matrix4d KdlReference::fk(const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_size(q, arm_.dof());
  q_.data = q;
  KDL::Frame f;
  if (fk_solver_.JntToCart(q_, f) < 0) throw std::runtime_error("KDL FK failed");
  return to_matrix(f);
}

Eigen::MatrixXd KdlReference::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_size(q, arm_.dof());
  q_.data = q;
  if (jac_solver_.JntToJac(q_, jac_) < 0) throw std::runtime_error("KDL Jacobian failed");
  return jac_.data;
}

int KdlReference::ik_lma(const Eigen::Matrix4d& target, const Eigen::Ref<const Eigen::VectorXd>& q0,
                         Eigen::VectorXd& q_out) {
  check_size(q0, arm_.dof());
  q_.data = q0;
  const int status = ik_solver_->CartToJnt(q_, to_frame(target), q_out_);
  q_out = q_out_.data;
  return status;
}

}  // namespace baxter::kinematics
