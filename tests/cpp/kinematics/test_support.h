// Shared helpers of the kinematics tests: paths, random joint vectors, pose comparisons.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>

#include "kinematics/arm.h"
#include "kinematics/rigid_transform.h"

namespace kinematics_test {

// The message of the std::invalid_argument `f` throws (a marker string when it throws none).
inline std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument thrown>";
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

inline std::string project_urdf() {
  return std::string(BAXTER_SOURCE_DIR) + "/urdf/baxter_right_arm.urdf";
}

// Rethink's published URDF, in the shared data folder beside the repository (absent on CI).
inline std::string reference_urdf() {
  return std::string(BAXTER_SOURCE_DIR) + "/../shared/reference/baxter.urdf";
}
inline bool have_reference() { return std::filesystem::exists(reference_urdf()); }

inline Eigen::VectorXd random_q(const baxter::kinematics::Arm& arm, std::mt19937_64& rng) {
  Eigen::VectorXd q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    q[i] = std::uniform_real_distribution<double>(arm.lower()[i], arm.upper()[i])(rng);
  }
  return q;
}

inline double position_gap(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return (a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm();
}

inline double rotation_gap(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d Ra = a.topLeftCorner<3, 3>();
  const Eigen::Matrix3d Rb = b.topLeftCorner<3, 3>();
  return baxter::kinematics::rotation_log(Ra * Rb.transpose()).norm();
}

}  // namespace kinematics_test
