// Our URDF -> KDL tree builder (instead of Debian's kdl_parser, which drags in ROS-era dependencies
// and silently turns unsupported joints into fixed ones).
#pragma once

#include <kdl/tree.hpp>
#include <string>
#include <urdf_model/model.h>

namespace baxter::kinematics {

// One KDL segment per URDF link below the root, named after the link: its joint is the link's parent
// joint (fixed -> KDL::Joint::None, revolute/continuous -> RotAxis, prismatic -> TransAxis, with the
// joint origin and the axis expressed in the parent link frame), its tip frame the joint origin, its
// inertia the link's inertial (zero when absent). Floating and planar joints throw
// std::invalid_argument naming `source` and the joint: a serial-chain solver cannot use them.
KDL::Tree build_kdl_tree(const urdf::ModelInterface& model, const std::string& source);

// urdfdom's pose (translation + quaternion) as a KDL frame.
KDL::Frame to_kdl(const urdf::Pose& pose);

}  // namespace baxter::kinematics
