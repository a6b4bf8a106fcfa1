// Hand-rolled forward kinematics and Jacobian of a serial chain, over transforms precomputed from a
// KDL chain. Every joint is re-expressed as a rotation (or translation) about local z, with the fixed
// transforms between joints folded together, so one evaluation is n sin/cos pairs and n+1 rigid
// compositions -- no per-segment virtual calls or Frame temporaries as in KDL's recursive solvers.
// Const and allocation-free: safe to share between threads (KDL's Joint caches state in mutable
// members, its solvers are not).
#pragma once

#include <cstdint>
#include <kdl/chain.hpp>
#include <string>
#include <vector>

#include "kinematics/rigid_transform.h"

namespace baxter::kinematics {

// A KDL frame as our Pose (KDL is only the chain's source; the math is ours).
Pose to_pose(const KDL::Frame& f);

class SerialChain {
 public:
  static constexpr int kMaxJoints = 32;
  enum class JointKind : std::uint8_t { Revolute, Prismatic };

  // Throws std::invalid_argument if the chain has more than kMaxJoints movable joints or a KDL joint
  // type it does not know.
  explicit SerialChain(const KDL::Chain& chain);

  int dof() const { return static_cast<int>(kind_.size()); }
  const std::vector<std::string>& joint_names() const { return names_; }
  JointKind kind(int i) const { return kind_[static_cast<std::size_t>(i)]; }

  // The tip's pose in the base frame. q has dof() entries (not checked here: callers check).
  Pose fk(const double* q) const { return fk_attached(q, dof(), tip_offset()); }

  // A frame rigidly attached after joint `after_joint` (0 = to the base, dof() = to the last joint's
  // link) at `offset` from that joint's internal frame: its pose in the base frame.
  Pose fk_attached(const double* q, int after_joint, const Pose& offset) const;

  // Pose and geometric Jacobian (6 x dof, column-major, rows vx vy vz wx wy wz, reference point the
  // frame's origin, expressed in the base frame -- KDL's convention) of an attached frame.
  void fk_jacobian(const double* q, int after_joint, const Pose& offset, Pose& pose,
                   double* jacobian) const;

  // The internal frame after `after_joint` joints at q = 0 (to turn frame poses into offsets).
  Pose joint_frame_at_zero(int after_joint) const;

  // The tip's offset from the last joint's internal frame.
  const Pose& tip_offset() const { return fixed_.back(); }

  // Distance from the first joint's origin beyond which no q can put the tip (triangle inequality
  // over the fixed translations): a cheap reachability bound for IK.
  double reach_bound() const { return reach_bound_; }
  // The first joint's origin in the base frame (does not move with q).
  const Eigen::Vector3d& first_joint_origin() const { return fixed_.front().p; }

 private:
  std::vector<Pose> fixed_;  // dof()+1: fixed_[i] precedes joint i, fixed_.back() leads to the tip
  std::vector<JointKind> kind_;
  std::vector<std::string> names_;
  double reach_bound_ = 0.0;
};

}  // namespace baxter::kinematics
