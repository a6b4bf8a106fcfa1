// Inverse kinematics of a SerialChain's tip: Levenberg-Marquardt on the pose error with joint
// limits as box constraints (steps are projected into the limits; joints pinned at a limit and pushed
// outwards drop out of the step), with seeded random restarts when a descent stalls.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "kinematics/rigid_transform.h"
#include "kinematics/serial_chain.h"

namespace baxter::kinematics {

struct IkOptions {
  double position_tolerance = 1e-5;  // m, on |p_target - p|
  double rotation_tolerance = 1e-4;  // rad, on the angle of R_target R^T
  // Metres per radian when position and orientation errors are weighed together. 0 = position only
  // (orientation is then neither fitted nor checked).
  double orientation_weight = 0.2;
  int max_iterations = 100;  // per attempt
  int max_restarts = 40;     // random restarts after the attempt from q0
  std::uint64_t seed = 0;    // of the restarts' random joint vectors
};

struct IkResult {
  Eigen::VectorXd q;            // the best joint vector found (within limits)
  bool converged = false;       // both tolerances met
  double position_error = 0.0;  // m
  double rotation_error = 0.0;  // rad
  int iterations = 0;           // over all attempts
  int restarts = 0;             // random restarts used
};

// Solves for q with fk(q) = target, starting at q0 (projected into [lower, upper]). Never throws on
// failure: `converged` says whether it succeeded. Inputs are assumed checked by the caller.
IkResult solve_ik(const SerialChain& chain, const Eigen::VectorXd& lower,
                  const Eigen::VectorXd& upper, const Pose& target, const Eigen::VectorXd& q0,
                  const IkOptions& options);

}  // namespace baxter::kinematics
