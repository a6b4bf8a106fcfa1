// Where the board is, in the camera's frame, from one image: the board extractor's four sub-pixel
// corners, the board's known physical size on the screen and the camera intrinsics the robot
// believes (K and distortion) -> cv::solvePnP: IPPE_SQUARE's two solutions (exact for four coplanar
// corners of a square) and the iterative solver's, each refined by Levenberg-Marquardt, the best one
// in front of the camera and facing it kept -> the pose, and how well it explains the corners
// (reprojection error in pixels). Not finding the board, or a pose that does not explain the corners, is an answer
// (`found` false, `reason`), never a guess.
//
// Frames: the board frame has its origin at the board's centre on the glass, x along the board's
// top edge to the right, y up the screen (from the bottom row to the top row), z out of the glass.
// The camera frame is OpenCV's: x right, y down, z along the optical axis. Pixel coordinates are
// OpenCV's: pixel (i, j) has its centre at (i, j).
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/board_extractor.h"

namespace baxter::vision {

struct Localization {
  bool found = false;
  std::string reason;               // empty when found
  cv::Matx44d board_in_camera = cv::Matx44d::eye();  // T_camera_board
  double rms_px = 0.0;              // reprojection error of the four corners
  double max_px = 0.0;
  Quad corners{};                   // the image corners used (TL, TR, BR, BL)
};

class ScreenLocalizer {
 public:
  // board_side_m: the board's side on the glass. k: the believed 3x3 intrinsics; distortion: the
  // believed OpenCV distortion coefficients (empty, or 4, 5, 8, 12 or 14 of them).
  // max_rms_px: a fit worse than this is not a localization.
  ScreenLocalizer(double board_side_m, const cv::Matx33d& k, const std::vector<double>& distortion,
                  double max_rms_px = 1.5, const ExtractorOptions& options = ExtractorOptions{});

  // Finds the board in `image` and locates it.
  const Localization& locate(const cv::Mat& image, Channels channels = Channels::kBgr);

  // Locates a board whose image corners are known (TL, TR, BR, BL).
  const Localization& locate_corners(const Quad& corners);

  const cv::Matx33d& intrinsics() const { return k_; }

 private:
  double side_;
  cv::Matx33d k_;
  cv::Mat k_mat_, distortion_;
  double max_rms_px_;
  BoardExtractor extractor_;
  Localization result_;
  std::vector<cv::Point3d> object_;
  std::vector<cv::Point2d> image_, undistorted_, reprojected_;
};

}  // namespace baxter::vision
