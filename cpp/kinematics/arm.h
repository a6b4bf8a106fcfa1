// Baxter's arm (or any serial chain of a URDF) between a base and a tip link: forward kinematics of
// the tip and of any frame the chain moves, the geometric Jacobian, inverse kinematics within the
// joint limits, and the joints' limits. The URDF is parsed by urdfdom, turned into a KDL tree by our
// builder, and the base->tip KDL chain is evaluated by our SerialChain (validated against KDL's
// solvers in the tests). All methods are const and thread-safe.
#pragma once

#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <kdl/tree.hpp>
#include <map>
#include <string>
#include <vector>

#include "kinematics/ik_solver.h"
#include "kinematics/rigid_transform.h"
#include "kinematics/serial_chain.h"

namespace baxter::kinematics {

class Arm {
 public:
  // Throws std::invalid_argument when the file cannot be read or is malformed (naming the file and the
  // problem), when base or tip is not a link (listing the links), or when tip is not below base.
  Arm(const std::string& urdf_path, const std::string& base = "base",
      const std::string& tip = "right_hand");
  // The same from URDF text; `source` names it in messages.
  static Arm from_urdf_string(const std::string& xml, const std::string& source,
                              const std::string& base = "base",
                              const std::string& tip = "right_hand");

  const std::string& source() const { return source_; }
  const std::string& base() const { return base_; }
  const std::string& tip() const { return tip_; }
  int dof() const { return chain_.dof(); }
  const std::vector<std::string>& joint_names() const { return chain_.joint_names(); }
  // Position limits (rad or m; +-inf for continuous joints), velocity limits, effort limits, damping.
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& velocity_limits() const { return velocity_; }
  const Eigen::VectorXd& effort_limits() const { return effort_; }
  const Eigen::VectorXd& damping() const { return damping_; }
  // Every link whose pose in the base frame this chain determines, sorted.
  std::vector<std::string> frame_names() const;

  // q must have dof() finite entries, else std::invalid_argument saying the expected length.
  Eigen::Matrix4d fk(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  // Pose of any frame of frame_names(); an unknown frame throws std::invalid_argument listing them.
  Eigen::Matrix4d fk_frame(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const std::string& frame) const;
  // 6 x dof geometric Jacobian of the tip (rows vx vy vz wx wy wz, base frame, reference point at the
  // tip's origin), and the same for any frame of frame_names().
  Eigen::MatrixXd jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  Eigen::MatrixXd jacobian_frame(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const std::string& frame) const;

  // IK of the tip. `target` is a 4x4 rigid transform in the base frame (checked), q0 the start
  // (projected into the limits). solve_ik reports failure in the result; ik throws
  // std::runtime_error with the best errors reached when it does not converge, and a target
  // beyond the arm's reach is reported as such without iterating.
  IkResult solve_ik(const Eigen::Matrix4d& target, const Eigen::Ref<const Eigen::VectorXd>& q0,
                    const IkOptions& options = IkOptions()) const;
  Eigen::VectorXd ik(const Eigen::Matrix4d& target, const Eigen::Ref<const Eigen::VectorXd>& q0,
                     const IkOptions& options = IkOptions()) const;
  // Why solve_ik failed, in words (empty when it converged).
  std::string describe_failure(const Eigen::Matrix4d& target, const IkResult& result,
                               const IkOptions& options) const;

  // Allocation-free hot path for callers that checked q themselves (q has dof() entries).
  Pose fk_unchecked(const double* q) const { return chain_.fk(q); }

  const SerialChain& chain() const { return chain_; }
  const KDL::Tree& kdl_tree() const { return tree_; }
  const KDL::Chain& kdl_chain() const { return kdl_chain_; }

 private:
  struct Attachment {
    int after_joint = 0;  // how many chain joints move the frame
    Pose offset;          // from that joint's internal frame
  };
  struct Parsed;
  Arm(const Parsed& parsed, const std::string& source, const std::string& base,
      const std::string& tip);

  void check_q(const Eigen::Ref<const Eigen::VectorXd>& q, const char* what) const;
  const Attachment& attachment(const std::string& frame) const;
  bool beyond_reach(const Pose& target, double* distance) const;

  std::string source_, base_, tip_;
  KDL::Tree tree_;
  KDL::Chain kdl_chain_;
  SerialChain chain_;
  Eigen::VectorXd lower_, upper_, velocity_, effort_, damping_;
  std::map<std::string, Attachment> frames_;
  std::map<std::string, std::string> unavailable_;  // link -> why its pose is not determined
};

}  // namespace baxter::kinematics
