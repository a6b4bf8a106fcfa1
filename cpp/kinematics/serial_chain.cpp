#include "kinematics/serial_chain.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <stdexcept>

namespace baxter::kinematics {
namespace {

// A rotation taking local z onto `axis` (unit), so that Rot(axis, q) = A Rz(q) A^T.
Eigen::Matrix3d align_z_to(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
}

Pose translation(const Eigen::Vector3d& t) {
  Pose out;
  out.p = t;
  return out;
}

Pose rotation(const Eigen::Matrix3d& R) {
  Pose out;
  out.R = R;
  return out;
}

// T <- T * Rz(q) (only the first two rotation columns change).
inline void turn_about_local_z(Pose& T, double q) {
  const double c = std::cos(q);
  const double s = std::sin(q);
  const Eigen::Vector3d x = T.R.col(0);
  const Eigen::Vector3d y = T.R.col(1);
  T.R.col(0) = c * x + s * y;
  T.R.col(1) = c * y - s * x;
}

inline void apply_joint(Pose& T, SerialChain::JointKind kind, double q) {
  if (kind == SerialChain::JointKind::Revolute) {
    turn_about_local_z(T, q);
  } else {
    T.p += q * T.R.col(2);
  }
}

}  // namespace

Pose to_pose(const KDL::Frame& f) {
  Pose out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.R(r, c) = f.M(r, c);
    out.p(r) = f.p(r);
  }
  return out;
}

SerialChain::SerialChain(const KDL::Chain& chain) {
  // Accumulates the fixed part since the last movable joint.
  Pose pending = Pose::identity();
  for (const KDL::Segment& segment : chain.segments) {
    const KDL::Joint& joint = segment.getJoint();
    // pose(q) = RotAbout(axis through origin, q) * pose(0)   (rotational)
    //         = Trans(axis * q) * pose(0)                      (prismatic)
    const Pose at_zero = to_pose(segment.pose(0.0));
    switch (joint.getType()) {
      case KDL::Joint::Fixed:
        pending = pending * at_zero;
        break;
      case KDL::Joint::RotAxis:
      case KDL::Joint::RotX:
      case KDL::Joint::RotY:
      case KDL::Joint::RotZ:
      case KDL::Joint::TransAxis:
      case KDL::Joint::TransX:
      case KDL::Joint::TransY:
      case KDL::Joint::TransZ: {
        const bool rotational = joint.getType() == KDL::Joint::RotAxis ||
                                joint.getType() == KDL::Joint::RotX ||
                                joint.getType() == KDL::Joint::RotY ||
                                joint.getType() == KDL::Joint::RotZ;
        const KDL::Vector a = joint.JointAxis();
        const KDL::Vector o = joint.JointOrigin();
        const Eigen::Vector3d axis = Eigen::Vector3d(a.x(), a.y(), a.z()).normalized();
        const Eigen::Vector3d origin(o.x(), o.y(), o.z());
        const Pose A = rotation(align_z_to(axis));
        if (rotational) {
          fixed_.push_back(pending * translation(origin) * A);
          pending = A.inverse() * translation(-origin) * at_zero;
          kind_.push_back(JointKind::Revolute);
        } else {
          fixed_.push_back(pending * A);
          pending = A.inverse() * at_zero;
          kind_.push_back(JointKind::Prismatic);
        }
        names_.push_back(joint.getName());
        break;
      }
      default:
        throw std::invalid_argument("SerialChain: joint '" + joint.getName() +
                                    "' has a KDL joint type it cannot evaluate");
    }
  }
  fixed_.push_back(pending);
  if (dof() > kMaxJoints) {
    throw std::invalid_argument("SerialChain: the chain has " + std::to_string(dof()) +
                                " movable joints, at most " + std::to_string(kMaxJoints) +
                                " are supported");
  }
  for (std::size_t i = 1; i < fixed_.size(); ++i) reach_bound_ += fixed_[i].p.norm();
  // Prismatic travel is unbounded here; the Arm does not use the bound for such chains.
  for (JointKind k : kind_) {
    if (k == JointKind::Prismatic) reach_bound_ = INFINITY;
  }
}

Pose SerialChain::fk_attached(const double* q, int after_joint, const Pose& offset) const {
  if (after_joint == 0) return offset;
  Pose T = fixed_[0];
  for (int i = 0;; ++i) {
    apply_joint(T, kind_[static_cast<std::size_t>(i)], q[i]);
    if (i + 1 == after_joint) break;
    T = T * fixed_[static_cast<std::size_t>(i) + 1];
  }
  return T * offset;
}

void SerialChain::fk_jacobian(const double* q, int after_joint, const Pose& offset, Pose& pose,
                              double* jacobian) const {
  const int n = dof();
  std::array<Eigen::Vector3d, kMaxJoints> axes;
  std::array<Eigen::Vector3d, kMaxJoints> origins;
  if (after_joint == 0) {
    pose = offset;
  } else {
    Pose T = fixed_[0];
    for (int i = 0;; ++i) {
      // A joint's axis (local z) and origin do not move with its own angle.
      axes[static_cast<std::size_t>(i)] = T.R.col(2);
      origins[static_cast<std::size_t>(i)] = T.p;
      apply_joint(T, kind_[static_cast<std::size_t>(i)], q[i]);
      if (i + 1 == after_joint) break;
      T = T * fixed_[static_cast<std::size_t>(i) + 1];
    }
    pose = T * offset;
  }
  Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic>> J(jacobian, 6, n);
  for (int i = 0; i < n; ++i) {
    if (i >= after_joint) {
      J.col(i).setZero();
      continue;
    }
    const Eigen::Vector3d& z = axes[static_cast<std::size_t>(i)];
    if (kind_[static_cast<std::size_t>(i)] == JointKind::Revolute) {
      J.col(i).head<3>() = z.cross(pose.p - origins[static_cast<std::size_t>(i)]);
      J.col(i).tail<3>() = z;
    } else {
      J.col(i).head<3>() = z;
      J.col(i).tail<3>().setZero();
    }
  }
}

Pose SerialChain::joint_frame_at_zero(int after_joint) const {
  const std::vector<double> zeros(static_cast<std::size_t>(dof()), 0.0);
  return fk_attached(zeros.data(), after_joint, Pose::identity());
}

}  // namespace baxter::kinematics
