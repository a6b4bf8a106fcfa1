#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "reference_images.h"
#include "vision/image_ops.h"
#include "vision/screen_localizer.h"

namespace bv = baxter::vision;
using bv::testing::web2048_dir;
using bv::testing::web2048_image;

namespace {

const cv::Matx33d kK(403.78, 0, 319.5, 0, 403.78, 199.5, 0, 0, 1);
constexpr double kSide = 0.056;

// The board 17 cm below the camera, tilted and turned a little.
cv::Matx44d board_pose(double x, double y, double z, double yaw, double tilt) {
  cv::Matx33d r;
  cv::Rodrigues(cv::Vec3d(tilt, 0.0, 0.0), r);
  cv::Matx33d rz;
  cv::Rodrigues(cv::Vec3d(0.0, 0.0, yaw), rz);
  // The board's y up the screen is the image's up (-y of the camera): a half turn about x.
  const cv::Matx33d flip(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const cv::Matx33d rot = flip * rz * r;
  cv::Matx44d t = cv::Matx44d::eye();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t(i, j) = rot(i, j);
  t(0, 3) = x, t(1, 3) = y, t(2, 3) = z;
  return t;
}

bv::Quad project_corners(const cv::Matx44d& pose, const std::vector<double>& dist = {}) {
  const double h = kSide / 2;
  const std::vector<cv::Point3d> obj = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  cv::Matx33d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = pose(i, j);
  cv::Vec3d rvec;
  cv::Rodrigues(r, rvec);
  std::vector<cv::Point2d> px;
  cv::projectPoints(obj, rvec, cv::Vec3d(pose(0, 3), pose(1, 3), pose(2, 3)), cv::Mat(kK), dist, px);
  bv::Quad q;
  for (int i = 0; i < 4; ++i) q[i] = cv::Point2f(static_cast<float>(px[i].x), static_cast<float>(px[i].y));
  return q;
}

double position_error(const cv::Matx44d& a, const cv::Matx44d& b) {
  return std::sqrt(std::pow(a(0, 3) - b(0, 3), 2) + std::pow(a(1, 3) - b(1, 3), 2) + std::pow(a(2, 3) - b(2, 3), 2));
}

// Rotation of b against a about the board's normal (yaw on the glass), and the angle between the two
// normals (tilt): four corners fix the first far better than the second.
double yaw_error(const cv::Matx44d& a, const cv::Matx44d& b) {
  cv::Matx33d ra, rb;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ra(i, j) = a(i, j), rb(i, j) = b(i, j);
  const cv::Matx33d e = ra.t() * rb;
  return std::abs(std::atan2(e(1, 0), e(0, 0)));
}

double tilt_error(const cv::Matx44d& a, const cv::Matx44d& b) {
  const double dot = a(0, 2) * b(0, 2) + a(1, 2) * b(1, 2) + a(2, 2) * b(2, 2);
  return std::acos(std::clamp(dot, -1.0, 1.0));
}

double angle_error(const cv::Matx44d& a, const cv::Matx44d& b) {
  cv::Matx33d ra, rb;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ra(i, j) = a(i, j), rb(i, j) = b(i, j);
  cv::Vec3d w;
  cv::Rodrigues(ra.t() * rb, w);
  return cv::norm(w);
}

}  // namespace

TEST(ScreenLocalizer, ExactCornersGiveTheExactPose) {
  bv::ScreenLocalizer loc(kSide, kK, {});
  for (const auto& truth : {board_pose(0.0, 0.0, 0.17, 0.0, 0.0), board_pose(0.02, -0.01, 0.19, 0.3, 0.2),
                            board_pose(-0.03, 0.02, 0.15, -0.5, -0.25)}) {
    const bv::Localization& l = loc.locate_corners(project_corners(truth));
    ASSERT_TRUE(l.found) << l.reason;
    EXPECT_LT(position_error(l.board_in_camera, truth), 1e-5);
    EXPECT_LT(angle_error(l.board_in_camera, truth), 1e-4);
    EXPECT_LT(l.rms_px, 1e-3);
  }
}

TEST(ScreenLocalizer, BelievedDistortionIsUndone) {
  const std::vector<double> dist = {-0.06, 0.02, 0.0, 0.0, 0.0};
  const cv::Matx44d truth = board_pose(0.05, 0.04, 0.17, 0.2, 0.1);  // off-centre, where distortion acts
  bv::ScreenLocalizer knows(kSide, kK, dist), ignores(kSide, kK, {});
  const bv::Quad seen = project_corners(truth, dist);
  const bv::Localization& a = knows.locate_corners(seen);
  ASSERT_TRUE(a.found);
  EXPECT_LT(position_error(a.board_in_camera, truth), 1e-5);
  const bv::Localization& b = ignores.locate_corners(seen);
  EXPECT_GT(position_error(b.board_in_camera, truth), 5e-4);  // half a millimetre off without it
}

TEST(ScreenLocalizer, CornersThatNoSquareExplainsAreNotALocalization) {
  bv::ScreenLocalizer loc(kSide, kK, {}, 1.0);
  bv::Quad q = project_corners(board_pose(0.0, 0.0, 0.17, 0.1, 0.0));
  q[2] += cv::Point2f(12.f, 9.f);  // one corner far off: a kite, not a square in perspective
  const bv::Localization& l = loc.locate_corners(q);
  EXPECT_FALSE(l.found);
  EXPECT_NE(l.reason.find("reprojection"), std::string::npos) << l.reason;
  EXPECT_GT(l.rms_px, 1.0);
}

TEST(ScreenLocalizer, LocatesAScreenshotWarpedToAKnownPose) {
  if (!std::filesystem::exists(web2048_dir() / "meta.json"))
    GTEST_SKIP() << "reference screenshots not found at " << web2048_dir();
  // 0013.png on a wider page (its own page margin would be 4 px at this scale, closer than the
  // phone's to the board), the board's corners found in it, warped to where the pose puts them.
  cv::Mat shot;
  cv::copyMakeBorder(bv::load_bgr(web2048_image(13)), shot, 300, 300, 300, 300, cv::BORDER_CONSTANT,
                     cv::Scalar(239, 248, 250));
  bv::BoardExtractor extractor;
  const bv::Extraction& e = extractor.extract(shot);
  ASSERT_TRUE(e.found);
  const bv::Quad in_shot = e.corners;
  bv::ScreenLocalizer loc(kSide, kK, {});
  for (const auto& truth : {board_pose(0.0, 0.0, 0.17, 0.05, 0.0), board_pose(0.015, -0.01, 0.18, -0.2, 0.15)}) {
    const bv::Quad target = project_corners(truth);
    const std::array<cv::Point2f, 4> src = {in_shot[0], in_shot[1], in_shot[2], in_shot[3]};
    const std::array<cv::Point2f, 4> dst = {target[0], target[1], target[2], target[3]};
    // The screenshot's pixel centres are at integers, as the warp assumes.
    const cv::Mat view = bv::warp_perspective(shot, bv::perspective_transform(src, dst), 640, 400,
                                              cv::Scalar(80, 110, 140));
    const bv::Localization& l = loc.locate(view);
    ASSERT_TRUE(l.found) << l.reason;
    EXPECT_LT(position_error(l.board_in_camera, truth), 0.5e-3);
    EXPECT_LT(yaw_error(l.board_in_camera, truth), 0.25 * M_PI / 180.0);  // 0.11 and 0.05 deg measured
    EXPECT_LT(tilt_error(l.board_in_camera, truth), 1.5 * M_PI / 180.0);
    EXPECT_LT(l.rms_px, 0.3);
  }
}

TEST(ScreenLocalizer, NoBoardIsNotFoundAndBadSettingsThrow) {
  bv::ScreenLocalizer loc(kSide, kK, {});
  const bv::Localization& l = loc.locate(cv::Mat(400, 640, CV_8UC3, cv::Scalar::all(128)));
  EXPECT_FALSE(l.found);
  EXPECT_NE(l.reason.find("board not found"), std::string::npos);
  EXPECT_THROW(bv::ScreenLocalizer(0.0, kK, {}), std::invalid_argument);
  EXPECT_THROW(bv::ScreenLocalizer(kSide, kK, {0.1, 0.2, 0.3}), std::invalid_argument);
  EXPECT_THROW(bv::ScreenLocalizer(kSide, cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 1, 1), {}), std::invalid_argument);
}
