// KDL's own solvers over an Arm's KDL chain: the reference our SerialChain is checked against in the
// tests, and the in-run baseline of the benchmarks. Not thread-safe (KDL's solvers and joints keep
// mutable state): one instance per thread.
#pragma once

#include <Eigen/Core>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <memory>

#include "kinematics/arm.h"

namespace baxter::kinematics {

class KdlReference {
 public:
  // ik_eps: KDL LMA's stopping threshold on the norm of the weighted pose error (position in m,
  // rotation in rad weighted by 0.2 m/rad, as in our solver).
  explicit KdlReference(const Arm& arm, double ik_eps = 1e-5);

  Eigen::Matrix4d fk(const Eigen::Ref<const Eigen::VectorXd>& q);
  Eigen::MatrixXd jacobian(const Eigen::Ref<const Eigen::VectorXd>& q);
  // KDL's Levenberg-Marquardt IK (no joint limits, no restarts, at most 500 iterations). Returns
  // KDL's status code (>= 0: success).
  int ik_lma(const Eigen::Matrix4d& target, const Eigen::Ref<const Eigen::VectorXd>& q0,
             Eigen::VectorXd& q_out);

 private:
  const Arm& arm_;
  KDL::Chain chain_;  // a private copy: KDL's joints cache state
  KDL::ChainFkSolverPos_recursive fk_solver_;
  KDL::ChainJntToJacSolver jac_solver_;
  std::unique_ptr<KDL::ChainIkSolverPos_LMA> ik_solver_;
  KDL::JntArray q_, q_out_;
  KDL::Jacobian jac_;
};

}  // namespace baxter::kinematics
