#include "vision/screen_localizer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>

namespace baxter::vision {

ScreenLocalizer::ScreenLocalizer(double board_side_m, const cv::Matx33d& k, const std::vector<double>& distortion,
                                 double max_rms_px, const ExtractorOptions& options)
    : side_(board_side_m), k_(k), max_rms_px_(max_rms_px), extractor_(options) {
  if (!(board_side_m > 0.0 && board_side_m < 10.0))
    throw std::invalid_argument("ScreenLocalizer: board_side_m must be in (0, 10) m");
  if (!(k(0, 0) > 0.0 && k(1, 1) > 0.0) || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0)
    throw std::invalid_argument("ScreenLocalizer: k must be a pinhole intrinsic matrix (positive focal lengths, "
                                "last row 0 0 1)");
  const size_t n = distortion.size();
  if (!(n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14))
    throw std::invalid_argument("ScreenLocalizer: distortion must have 0, 4, 5, 8, 12 or 14 coefficients, got " +
                                std::to_string(n));
  for (double d : distortion)
    if (!std::isfinite(d)) throw std::invalid_argument("ScreenLocalizer: distortion coefficients must be finite");
  if (!(max_rms_px > 0.0)) throw std::invalid_argument("ScreenLocalizer: max_rms_px must be positive");
  k_mat_ = cv::Mat(k, true);
  distortion_ = n ? cv::Mat(distortion, true).reshape(1, 1) : cv::Mat();
  // IPPE_SQUARE's corner order: (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2) -- TL, TR, BR,
  // BL with y up the screen.
  const double h = 0.5 * side_;
  object_ = {{-h, h, 0.0}, {h, h, 0.0}, {h, -h, 0.0}, {-h, -h, 0.0}};
  image_.resize(4);
}

const Localization& ScreenLocalizer::locate(const cv::Mat& image, Channels channels) {
  const Extraction& e = extractor_.extract(image, channels);
  if (!e.found) {
    result_ = Localization{};
    result_.reason = "board not found: " + e.reason;
    return result_;
  }
  return locate_corners(e.corners);
}

const Localization& ScreenLocalizer::locate_corners(const Quad& corners) {
  result_ = Localization{};
  result_.corners = corners;
  if (!is_convex(corners)) {
    result_.reason = "the corners do not form a convex quadrilateral";
    return result_;
  }
  for (int i = 0; i < 4; ++i) image_[i] = cv::Point2d(corners[i].x, corners[i].y);
  // Candidates: IPPE_SQUARE's (up to two) solutions, and the iterative solver's (IPPE degenerates
  // when the board is seen exactly head-on on the optical axis, which the viewing pose comes close
  // to). Each is refined (Levenberg-Marquardt); of those in front of the camera with the glass facing
  // it, the one with the smallest reprojection error is kept.
  std::vector<cv::Mat> rvecs, tvecs;
  cv::solvePnPGeneric(object_, image_, k_mat_, distortion_, rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE);
  cv::Mat rvec, tvec;
  if (cv::solvePnP(object_, image_, k_mat_, distortion_, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE)) {
    rvecs.push_back(rvec.clone());
    tvecs.push_back(tvec.clone());
  }
  double best_sum = -1.0;
  cv::Mat best_r, best_t;
  for (size_t i = 0; i < rvecs.size(); ++i) {
    cv::Mat r = rvecs[i].clone(), t = tvecs[i].clone();
    cv::solvePnPRefineLM(object_, image_, k_mat_, distortion_, r, t);
    cv::Matx33d rot;
    cv::Rodrigues(r, rot);
    const cv::Vec3d tv(t);
    const bool in_front = tv[2] > 0.0;
    const bool facing = (rot * cv::Vec3d(0, 0, 1)).dot(tv) < 0.0;  // the board's z points back at the camera
    if (!in_front || !facing) continue;
    cv::projectPoints(object_, r, t, k_mat_, distortion_, reprojected_);
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) sum += std::pow(cv::norm(reprojected_[k] - image_[k]), 2);
    if (best_sum < 0.0 || sum < best_sum) best_sum = sum, best_r = r, best_t = t;
  }
  if (best_sum < 0.0) {
    result_.reason = "no pose puts the board in front of the camera, facing it";
    return result_;
  }
  rvec = best_r, tvec = best_t;
  cv::projectPoints(object_, rvec, tvec, k_mat_, distortion_, reprojected_);
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double d = cv::norm(reprojected_[i] - image_[i]);
    sum += d * d;
    result_.max_px = std::max(result_.max_px, d);
  }
  result_.rms_px = std::sqrt(sum / 4.0);
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  const cv::Vec3d t(tvec);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) result_.board_in_camera(i, j) = r(i, j);
    result_.board_in_camera(i, 3) = t[i];
  }
  if (!(result_.rms_px <= max_rms_px_)) {
    result_.reason = "the pose does not explain the corners (reprojection error " + std::to_string(result_.rms_px) +
                     " px)";
    return result_;
  }
  result_.found = true;
  return result_;
}

}  // namespace baxter::vision
