// A rigid transform (rotation + translation) and the few operations the kinematics needs on it.
// Kept as R and p rather than a 4x4 so compositions cost 3x3 products, not 4x4 ones.
#pragma once

#include <Eigen/Core>

namespace baxter::kinematics {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();

  static Pose identity() { return Pose{}; }

  // this * other: first this, then other expressed in this frame.
  Pose operator*(const Pose& other) const {
    Pose out;
    out.R.noalias() = R * other.R;
    out.p.noalias() = R * other.p;
    out.p += p;
    return out;
  }

  Pose inverse() const {
    Pose out;
    out.R = R.transpose();
    out.p.noalias() = -(out.R * p);
    return out;
  }

  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = R;
    m.topRightCorner<3, 1>() = p;
    return m;
  }

  static Pose from_matrix(const Eigen::Matrix4d& m) {
    Pose out;
    out.R = m.topLeftCorner<3, 3>();
    out.p = m.topRightCorner<3, 1>();
    return out;
  }
};

// The rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix: the matrix logarithm.
// Accurate at small angles (series) and near pi (from the symmetric part), where the naive
// acos/sin formula loses digits.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R);

// Rotation about a unit axis by an angle (Rodrigues).
Eigen::Matrix3d rotation_about(const Eigen::Vector3d& unit_axis, double angle);

// Checks that a 4x4 matrix is a rigid transform: finite, last row (0 0 0 1), rotation orthonormal
// with determinant +1 within tolerance. Throws std::invalid_argument naming `what` and the defect.
void check_rigid_transform(const Eigen::Matrix4d& m, const char* what, double tolerance = 1e-6);

}  // namespace baxter::kinematics
