#include "kinematics/rigid_transform.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace baxter::kinematics {

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1.0) * 0.5, -1.0, 1.0);
  // w = 2 sin(theta) * axis
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double s = 0.5 * w.norm();
  if (c > 0.9999) {
    // theta / sin(theta) = 1 + theta^2 / 6 + O(theta^4); theta^2 ~ s^2 here (theta < 0.0142).
    return 0.5 * (1.0 + s * s / 6.0) * w;
  }
  const double theta = std::atan2(s, c);
  if (c > -0.99) {
    return (theta / (2.0 * s)) * w;
  }
  // Near pi the antisymmetric part vanishes; the symmetric part is c I + (1 - c) a a^T.
  const Eigen::Matrix3d B = 0.5 * (R + R.transpose()) - c * Eigen::Matrix3d::Identity();
  Eigen::Index k = 0;
  B.diagonal().maxCoeff(&k);
  Eigen::Vector3d axis = B.col(k) / std::sqrt(B(k, k) * (1.0 - c));
  if (axis.dot(w) < 0.0) axis = -axis;
  return theta * axis.normalized();
}

Eigen::Matrix3d rotation_about(const Eigen::Vector3d& unit_axis, double angle) {
  return Eigen::AngleAxisd(angle, unit_axis).toRotationMatrix();
}

void check_rigid_transform(const Eigen::Matrix4d& m, const char* what, double tolerance) {
  if (!m.allFinite()) {
    throw std::invalid_argument(std::string(what) + " contains a non-finite value");
  }
  const double bottom = (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  if (bottom > tolerance) {
    std::ostringstream msg;
    msg << what << " is not a homogeneous transform: its last row is ("
        << m.row(3).format(Eigen::IOFormat(6, Eigen::DontAlignCols, " ", " "))
        << "), expected (0 0 0 1)";
    throw std::invalid_argument(msg.str());
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > tolerance || R.determinant() < 0.0) {
    std::ostringstream msg;
    msg << what << " has a rotation part that is not a rotation (|R^T R - I| = " << ortho
        << ", det R = " << R.determinant() << ", tolerance " << tolerance << ")";
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace baxter::kinematics
