#include "kinematics/arm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "kinematics/kdl_tree_builder.h"
#include "kinematics/urdf_loader.h"

namespace baxter::kinematics {

struct Arm::Parsed {
  urdf::ModelInterfaceSharedPtr model;
};

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::vector<std::string> link_names(const urdf::ModelInterface& model) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  std::vector<std::string> names;
  for (const auto& l : links) names.push_back(l->name);
  std::sort(names.begin(), names.end());
  return names;
}

bool is_movable(const urdf::Joint& joint) { return joint.type != urdf::Joint::FIXED; }

// Movable joints from the root down to `link`, root first.
std::vector<std::string> movable_joints_above(const urdf::ModelInterface& model,
                                              const std::string& link) {
  std::vector<std::string> joints;
  for (urdf::LinkConstSharedPtr l = model.getLink(link); l && l->parent_joint; l = l->getParent()) {
    if (is_movable(*l->parent_joint)) joints.push_back(l->parent_joint->name);
  }
  std::reverse(joints.begin(), joints.end());
  return joints;
}

// Pose of `link` in the root frame with every joint at zero.
Pose pose_at_zero_in_root(const urdf::ModelInterface& model, const std::string& link) {
  KDL::Frame f = KDL::Frame::Identity();
  for (urdf::LinkConstSharedPtr l = model.getLink(link); l && l->parent_joint; l = l->getParent()) {
    f = to_kdl(l->parent_joint->parent_to_joint_origin_transform) * f;
  }
  return to_pose(f);
}

KDL::Chain extract_chain(const KDL::Tree& tree, const urdf::ModelInterface& model,
                         const std::string& source, const std::string& base,
                         const std::string& tip) {
  for (const std::string* name : {&base, &tip}) {
    if (!model.getLink(*name)) {
      throw std::invalid_argument("URDF file '" + source + "' has no link '" + *name + "' (asked as " +
                                  (name == &base ? "base" : "tip") + "); its links are: " +
                                  join(link_names(model)));
    }
  }
  bool below = false;
  for (urdf::LinkConstSharedPtr l = model.getLink(tip); l; l = l->getParent()) {
    if (l->name == base) {
      below = true;
      break;
    }
  }
  if (!below) {
    throw std::invalid_argument("URDF file '" + source + "': tip '" + tip +
                                "' is not below base '" + base +
                                "' in the link tree; the chain must run from a link down to one "
                                "of its descendants");
  }
  KDL::Chain chain;
  if (!tree.getChain(base, tip, chain)) {
    throw std::runtime_error("URDF file '" + source + "': KDL could not extract the chain " + base +
                             " -> " + tip);
  }
  return chain;
}

}  // namespace

Arm::Arm(const std::string& urdf_path, const std::string& base, const std::string& tip)
    : Arm(Parsed{load_urdf_file(urdf_path)}, urdf_path, base, tip) {}

Arm Arm::from_urdf_string(const std::string& xml, const std::string& source,
                          const std::string& base, const std::string& tip) {
  return Arm(Parsed{load_urdf_string(xml, source)}, source, base, tip);
}

Arm::Arm(const Parsed& parsed, const std::string& source, const std::string& base,
         const std::string& tip)
    : source_(source),
      base_(base),
      tip_(tip),
      tree_(build_kdl_tree(*parsed.model, source)),
      kdl_chain_(extract_chain(tree_, *parsed.model, source, base, tip)),
      chain_(kdl_chain_) {
  const urdf::ModelInterface& model = *parsed.model;
  const int n = chain_.dof();
  const double inf = std::numeric_limits<double>::infinity();
  lower_.resize(n);
  upper_.resize(n);
  velocity_.resize(n);
  effort_.resize(n);
  damping_.resize(n);
  for (int i = 0; i < n; ++i) {
    const urdf::JointConstSharedPtr joint = model.getJoint(joint_names()[static_cast<std::size_t>(i)]);
    const bool bounded = joint->type != urdf::Joint::CONTINUOUS && joint->limits;
    lower_[i] = bounded ? joint->limits->lower : -inf;
    upper_[i] = bounded ? joint->limits->upper : inf;
    if (bounded && !(lower_[i] <= upper_[i])) {
      std::ostringstream msg;
      msg << "URDF file '" << source << "': joint '" << joint->name << "' has lower limit "
          << lower_[i] << " above its upper limit " << upper_[i];
      throw std::invalid_argument(msg.str());
    }
    velocity_[i] = joint->limits && joint->limits->velocity > 0 ? joint->limits->velocity : inf;
    effort_[i] = joint->limits && joint->limits->effort > 0 ? joint->limits->effort : inf;
    damping_[i] = joint->dynamics ? joint->dynamics->damping : 0.0;
  }

  // Which links this chain places, and where relative to its joints' internal frames.
  const std::vector<std::string> base_joints = movable_joints_above(model, base);
  const std::set<std::string> base_set(base_joints.begin(), base_joints.end());
  const std::set<std::string> chain_set(joint_names().begin(), joint_names().end());
  const Pose base_at_zero_inv = pose_at_zero_in_root(model, base).inverse();
  for (const std::string& link : link_names(model)) {
    const std::vector<std::string> link_joints = movable_joints_above(model, link);
    const std::set<std::string> link_set(link_joints.begin(), link_joints.end());
    std::vector<std::string> foreign;  // movable joints between base and link outside the chain
    int moved_by = 0;
    for (const std::string& j : link_joints) {
      if (base_set.count(j)) continue;
      if (chain_set.count(j)) {
        ++moved_by;
      } else {
        foreign.push_back(j);
      }
    }
    for (const std::string& j : base_joints) {
      if (!link_set.count(j)) foreign.push_back(j);
    }
    if (!foreign.empty()) {
      unavailable_[link] = "it moves with joint(s) " + join(foreign) + ", not in the chain " +
                           base + " -> " + tip;
      continue;
    }
    // By the tree's structure the chain joints moving `link` are the chain's first `moved_by`.
    const Pose in_base = base_at_zero_inv * pose_at_zero_in_root(model, link);
    frames_[link] = Attachment{moved_by, chain_.joint_frame_at_zero(moved_by).inverse() * in_base};
  }
}

std::vector<std::string> Arm::frame_names() const {
  std::vector<std::string> names;
  for (const auto& kv : frames_) names.push_back(kv.first);
  return names;
}

void Arm::check_q(const Eigen::Ref<const Eigen::VectorXd>& q, const char* what) const {
  if (q.size() != dof()) {
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(q.size()) +
                                " entries, expected " + std::to_string(dof()) + " (" +
                                join(joint_names()) + ")");
  }
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) {
      throw std::invalid_argument(std::string(what) + " entry " + std::to_string(i) + " (" +
                                  joint_names()[static_cast<std::size_t>(i)] + ") is not finite");
    }
  }
}

const Arm::Attachment& Arm::attachment(const std::string& frame) const {
  const auto found = frames_.find(frame);
  if (found != frames_.end()) return found->second;
  const auto why = unavailable_.find(frame);
  if (why != unavailable_.end()) {
    throw std::invalid_argument("frame '" + frame + "' of URDF '" + source_ +
                                "' is not placed by this arm: " + why->second +
                                "; frames there are: " + join(frame_names()));
  }
  throw std::invalid_argument("unknown frame '" + frame + "' in URDF '" + source_ +
                              "'; frames there are: " + join(frame_names()));
}

Eigen::Matrix4d Arm::fk(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  check_q(q, "joint vector");
  return chain_.fk(q.data()).matrix();
}

Eigen::Matrix4d Arm::fk_frame(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const std::string& frame) const {
  const Attachment& a = attachment(frame);
  check_q(q, "joint vector");
  return chain_.fk_attached(q.data(), a.after_joint, a.offset).matrix();
}

Eigen::MatrixXd Arm::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  check_q(q, "joint vector");
  Eigen::MatrixXd J(6, dof());
  Pose pose;
  chain_.fk_jacobian(q.data(), dof(), chain_.tip_offset(), pose, J.data());
  return J;
}

Eigen::MatrixXd Arm::jacobian_frame(const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const std::string& frame) const {
  const Attachment& a = attachment(frame);
  check_q(q, "joint vector");
  Eigen::MatrixXd J(6, dof());
  Pose pose;
  chain_.fk_jacobian(q.data(), a.after_joint, a.offset, pose, J.data());
  return J;
}

bool Arm::beyond_reach(const Pose& target, double* distance) const {
  *distance = (target.p - chain_.first_joint_origin()).norm();
  return std::isfinite(chain_.reach_bound()) && *distance > chain_.reach_bound() + 1e-9;
}

IkResult Arm::solve_ik(const Eigen::Matrix4d& target, const Eigen::Ref<const Eigen::VectorXd>& q0,
                       const IkOptions& options) const {
  check_rigid_transform(target, "IK target pose");
  check_q(q0, "IK start q0");
  if (!(options.position_tolerance > 0) || !(options.rotation_tolerance > 0) ||
      !(options.orientation_weight >= 0) || options.max_iterations < 1 ||
      options.max_restarts < 0) {
    throw std::invalid_argument(
        "IK options: tolerances must be > 0, orientation_weight >= 0, max_iterations >= 1, "
        "max_restarts >= 0");
  }
  const Pose goal = Pose::from_matrix(target);
  double distance = 0.0;
  if (beyond_reach(goal, &distance)) {
    // No joint vector can get there: report the start, projected into the limits, as the best.
    IkResult r;
    r.q = q0.cwiseMax(lower_).cwiseMin(upper_);
    const Pose at = chain_.fk(r.q.data());
    r.position_error = (goal.p - at.p).norm();
    r.rotation_error = rotation_log(goal.R * at.R.transpose()).norm();
    return r;
  }
  return kinematics::solve_ik(chain_, lower_, upper_, goal, q0, options);
}

std::string Arm::describe_failure(const Eigen::Matrix4d& target, const IkResult& result,
                                  const IkOptions& options) const {
  if (result.converged) return "";
  std::ostringstream msg;
  const Pose goal = Pose::from_matrix(target);
  double distance = 0.0;
  const Eigen::IOFormat inline_format(6, Eigen::DontAlignCols, " ", " ");
  msg << "IK for " << tip_ << " in " << base_ << " frame, target position ("
      << goal.p.transpose().format(inline_format) << "): ";
  if (beyond_reach(goal, &distance)) {
    msg << "unreachable: the target is " << distance << " m from the first joint ("
        << joint_names().front() << ") but the arm reaches at most " << chain_.reach_bound()
        << " m";
    return msg.str();
  }
  msg << "no solution within the joint limits after " << result.iterations << " iterations and "
      << result.restarts << " random restarts; best position error " << result.position_error
      << " m (tolerance " << options.position_tolerance << "), rotation error "
      << result.rotation_error << " rad (tolerance " << options.rotation_tolerance
      << "); the pose is probably out of reach";
  return msg.str();
}

Eigen::VectorXd Arm::ik(const Eigen::Matrix4d& target, const Eigen::Ref<const Eigen::VectorXd>& q0,
                        const IkOptions& options) const {
  const IkResult result = solve_ik(target, q0, options);
  if (!result.converged) throw std::runtime_error(describe_failure(target, result, options));
  return result.q;
}

}  // namespace baxter::kinematics
