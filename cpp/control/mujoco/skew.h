// The cross-product matrix: skew(v) * w == v.cross(w).
#pragma once

#include <Eigen/Dense>

namespace baxter::control {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace baxter::control
