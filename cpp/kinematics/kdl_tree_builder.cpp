#include "kinematics/kdl_tree_builder.h"

#include <Eigen/Geometry>
#include <stdexcept>

namespace baxter::kinematics {
namespace {

KDL::Vector to_kdl_vector(const urdf::Vector3& v) { return KDL::Vector(v.x, v.y, v.z); }

KDL::Joint to_kdl_joint(const urdf::Joint& joint, const std::string& source) {
  const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
  switch (joint.type) {
    case urdf::Joint::FIXED:
      return KDL::Joint(joint.name, KDL::Joint::None);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
    case urdf::Joint::PRISMATIC: {
      const KDL::Vector axis_in_joint = to_kdl_vector(joint.axis);
      if (axis_in_joint.Norm() < 1e-9) {
        throw std::invalid_argument("URDF file '" + source + "': joint '" + joint.name +
                                    "' has a zero-length axis");
      }
      // KDL wants the axis in the parent frame; URDF gives it in the joint frame.
      const KDL::Vector axis = origin.M * axis_in_joint;
      const auto type =
          joint.type == urdf::Joint::PRISMATIC ? KDL::Joint::TransAxis : KDL::Joint::RotAxis;
      return KDL::Joint(joint.name, origin.p, axis / axis.Norm(), type);
    }
    case urdf::Joint::FLOATING:
    case urdf::Joint::PLANAR:
    case urdf::Joint::UNKNOWN:
    default:
      break;
  }
  const char* type_name = joint.type == urdf::Joint::FLOATING ? "floating"
                          : joint.type == urdf::Joint::PLANAR ? "planar"
                                                              : "unknown";
  throw std::invalid_argument("URDF file '" + source + "': joint '" + joint.name + "' is " +
                              type_name + "; only fixed, revolute, continuous and prismatic "
                              "joints can be turned into a KDL tree");
}

KDL::RigidBodyInertia to_kdl_inertia(const urdf::Inertial* inertial) {
  if (inertial == nullptr) return KDL::RigidBodyInertia::Zero();
  const urdf::Rotation& q = inertial->origin.rotation;
  const Eigen::Matrix3d R = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
  Eigen::Matrix3d I_inertial;  // about the centre of mass, in the inertial frame
  I_inertial << inertial->ixx, inertial->ixy, inertial->ixz,  //
      inertial->ixy, inertial->iyy, inertial->iyz,            //
      inertial->ixz, inertial->iyz, inertial->izz;
  // KDL wants it about the centre of mass but in the link frame's orientation.
  const Eigen::Matrix3d I_link = R * I_inertial * R.transpose();
  const urdf::Vector3& c = inertial->origin.position;
  return KDL::RigidBodyInertia(
      inertial->mass, KDL::Vector(c.x, c.y, c.z),
      KDL::RotationalInertia(I_link(0, 0), I_link(1, 1), I_link(2, 2), I_link(0, 1), I_link(0, 2),
                             I_link(1, 2)));
}

void add_children(const urdf::Link& parent, KDL::Tree& tree, const std::string& source) {
  for (const urdf::LinkSharedPtr& child : parent.child_links) {
    const urdf::Joint& joint = *child->parent_joint;
    const KDL::Segment segment(child->name, to_kdl_joint(joint, source),
                               to_kdl(joint.parent_to_joint_origin_transform),
                               to_kdl_inertia(child->inertial.get()));
    if (!tree.addSegment(segment, parent.name)) {
      throw std::invalid_argument("URDF file '" + source + "': link '" + child->name +
                                  "' could not be added to the KDL tree under '" + parent.name +
                                  "' (duplicate name?)");
    }
    add_children(*child, tree, source);
  }
}

}  // namespace

KDL::Frame to_kdl(const urdf::Pose& pose) {
  const urdf::Rotation& q = pose.rotation;
  return KDL::Frame(KDL::Rotation::Quaternion(q.x, q.y, q.z, q.w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

KDL::Tree build_kdl_tree(const urdf::ModelInterface& model, const std::string& source) {
  const urdf::LinkConstSharedPtr root = model.getRoot();
  if (!root) {
    throw std::invalid_argument("URDF file '" + source + "' has no root link");
  }
  KDL::Tree tree(root->name);
  add_children(*root, tree, source);
  return tree;
}

}  // namespace baxter::kinematics
