// Board detection under the light of the world's distribution: brighter and darker frames, white
// balance, the channel order, a glare patch, motion blur -- the board is found where it is, and a
// thing that is not the board is not found.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "reference_images.h"
#include "vision/board_extractor.h"
#include "vision/image_ops.h"

namespace bv = baxter::vision;
using bv::testing::web2048_dir;
using bv::testing::web2048_image;

namespace {

#define SKIP_WITHOUT_REFERENCE()                                                          \
  if (!std::filesystem::exists(web2048_dir() / "meta.json"))                              \
  GTEST_SKIP() << "reference screenshots not found at " << web2048_dir()

// Per-channel gains (in the image's channel order), saturating.
cv::Mat gains(const cv::Mat& image, double g0, double g1, double g2) {
  cv::Mat out;
  cv::multiply(image, cv::Scalar(g0, g1, g2), out);
  return out;
}

cv::Mat swap_channels(const cv::Mat& image) {
  cv::Mat out;
  cv::cvtColor(image, out, cv::COLOR_BGR2RGB);
  return out;
}

// A white Gaussian patch of peak `amplitude` grey levels, saturating, at `centre`.
cv::Mat glare(const cv::Mat& image, cv::Point2f centre, double sigma, double amplitude) {
  cv::Mat f;
  image.convertTo(f, CV_32FC3);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) {
      const double d2 = (x - centre.x) * (x - centre.x) + (y - centre.y) * (y - centre.y);
      const float a = static_cast<float>(amplitude * std::exp(-d2 / (2 * sigma * sigma)));
      f.at<cv::Vec3f>(y, x) += cv::Vec3f(a, a, a);
    }
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

cv::Mat horizontal_blur(const cv::Mat& image, int length) {
  cv::Mat out;
  cv::blur(image, out, cv::Size(length, 1));
  return out;
}

// The screenshot as the hand camera sees it: 640 x 400, the board about 170 px wide, seen at an angle.
cv::Mat camera_view(const cv::Mat& screenshot) {
  const std::array<cv::Point2f, 4> src = {cv::Point2f(0, 0), cv::Point2f(screenshot.cols, 0),
                                          cv::Point2f(screenshot.cols, screenshot.rows),
                                          cv::Point2f(0, screenshot.rows)};
  const std::array<cv::Point2f, 4> dst = {cv::Point2f(200, 60), cv::Point2f(420, 70), cv::Point2f(430, 330),
                                          cv::Point2f(190, 320)};
  return bv::warp_perspective(screenshot, bv::perspective_transform(src, dst), 640, 400,
                              cv::Scalar(90, 120, 150));
}

double max_corner_error(const bv::Quad& a, const bv::Quad& b) {
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) worst = std::max(worst, static_cast<double>(cv::norm(a[i] - b[i])));
  return worst;
}

struct Perturbation {
  std::string name;
  std::function<cv::Mat(const cv::Mat&, const bv::Quad&)> apply;
  double tolerance_px;  // of the corners against the clean image's
};

std::vector<Perturbation> perturbations() {
  return {
      // Not declared: found all the same; the corners, refined on luminance weighed for BGR, move a little.
      {"channels swapped", [](const cv::Mat& m, const bv::Quad&) { return swap_channels(m); }, 1.0},
      {"x1.4", [](const cv::Mat& m, const bv::Quad&) { return gains(m, 1.4, 1.4, 1.4); }, 2.0},
      {"x0.6", [](const cv::Mat& m, const bv::Quad&) { return gains(m, 0.6, 0.6, 0.6); }, 1.5},
      {"white balance 0.7/0.95/1.25 (BGR)", [](const cv::Mat& m, const bv::Quad&) { return gains(m, 1.25, 0.95, 0.7); }, 1.5},
      {"white balance 1.25/1.0/0.8 (BGR)", [](const cv::Mat& m, const bv::Quad&) { return gains(m, 0.8, 1.0, 1.25); }, 1.5},
      {"x1.4 and warm", [](const cv::Mat& m, const bv::Quad&) { return gains(m, 1.12, 1.4, 1.75); }, 2.0},
      {"7 px horizontal blur", [](const cv::Mat& m, const bv::Quad&) { return horizontal_blur(m, 7); }, 4.0},
      {"7 px blur, channels swapped",
       [](const cv::Mat& m, const bv::Quad&) { return swap_channels(horizontal_blur(m, 7)); }, 4.0},
      {"glare over a cell",
       [](const cv::Mat& m, const bv::Quad& q) {
         // Over the cell (1, 2), a tenth of the board wide, saturating its middle.
         const cv::Point2f c = q[0] + (q[1] - q[0]) * 0.62f + (q[3] - q[0]) * 0.38f;
         return glare(m, c, 0.08 * cv::norm(q[1] - q[0]), 300.0);
       },
       1.5},
  };
}

}  // namespace

TEST(BoardLight, EveryPerturbationOfEveryScreenshotIsFoundWhereTheBoardIs) {
  SKIP_WITHOUT_REFERENCE();
  bv::BoardExtractor extractor;
  // Every fourth screenshot keeps the test short (the figures for all 100 are in the benchmark notes).
  for (int i = 0; i < 100; i += 4) {
    const cv::Mat image = bv::load_bgr(web2048_image(i));
    const bv::Extraction& clean = extractor.extract(image);
    ASSERT_TRUE(clean.found) << "image " << i << ": " << clean.reason;
    const bv::Quad truth = clean.corners;
    for (const auto& p : perturbations()) {
      const bv::Extraction& e = extractor.extract(p.apply(image, truth));
      ASSERT_TRUE(e.found) << "image " << i << ", " << p.name << ": " << e.reason;
      EXPECT_LT(max_corner_error(e.corners, truth), p.tolerance_px) << "image " << i << ", " << p.name;
    }
  }
}

TEST(BoardLight, EveryPerturbationOfACameraViewIsFoundWhereTheBoardIs) {
  SKIP_WITHOUT_REFERENCE();
  bv::BoardExtractor extractor;
  for (int i : {0, 13, 37, 64, 99}) {
    const cv::Mat image = camera_view(bv::load_bgr(web2048_image(i)));
    const bv::Extraction& clean = extractor.extract(image);
    ASSERT_TRUE(clean.found) << "image " << i << ": " << clean.reason;
    const bv::Quad truth = clean.corners;
    for (const auto& p : perturbations()) {
      const bv::Extraction& e = extractor.extract(p.apply(image, truth));
      ASSERT_TRUE(e.found) << "image " << i << ", " << p.name << ": " << e.reason;
      EXPECT_LT(max_corner_error(e.corners, truth), p.tolerance_px) << "image " << i << ", " << p.name;
    }
  }
}

TEST(BoardLight, ChannelOrderChangesNeitherDetectionNorTheTilesWhenDeclared) {
  SKIP_WITHOUT_REFERENCE();
  bv::BoardExtractor extractor;
  const cv::Mat bgr = bv::load_bgr(web2048_image(13));
  const bv::Extraction& a = extractor.extract(bgr);
  ASSERT_TRUE(a.found);
  const bv::Quad corners = a.corners;
  const cv::Mat tiles = a.tiles.clone();
  const bv::Extraction& b = extractor.extract(swap_channels(bgr), bv::Channels::kRgb);
  ASSERT_TRUE(b.found);
  EXPECT_LT(max_corner_error(b.corners, corners), 1e-4);
  EXPECT_LT(cv::norm(b.tiles, tiles, cv::NORM_INF), 1e-5);
}

TEST(BoardLight, ParseChannelsNamesTheBadValue) {
  EXPECT_EQ(bv::parse_channels("bgr"), bv::Channels::kBgr);
  EXPECT_EQ(bv::parse_channels("rgb"), bv::Channels::kRgb);
  try {
    bv::parse_channels("RGBA");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("RGBA"), std::string::npos);
  }
}

TEST(BoardLight, OneTileBlownUpIsNotABoard) {
  SKIP_WITHOUT_REFERENCE();
  // 0037.png: the 2048 tile at row 0, column 2, with 10 px of the board around it, enlarged twice on
  // a page: a uniform square in a board-coloured frame, which checks of the gaps' uniformity and of
  // the cells' contrast alone take for a board (its inner "gaps" are tile colour, like its "cells").
  bv::BoardExtractor extractor;
  const cv::Mat image = bv::load_bgr(web2048_image(37));
  const bv::Extraction& e = extractor.extract(image);
  ASSERT_TRUE(e.found);
  const bv::Quad q = e.corners;
  const float side = static_cast<float>(cv::norm(q[1] - q[0]));
  const float pad = 0.033f * side, cell = (side - 5 * pad) / 4;
  const int margin = 10;
  const cv::Rect tile(static_cast<int>(q[0].x + 3 * pad + 2 * cell) - margin,
                      static_cast<int>(q[0].y + pad) - margin, static_cast<int>(cell) + 2 * margin,
                      static_cast<int>(cell) + 2 * margin);
  cv::Mat big;
  cv::resize(image(tile), big, cv::Size(), 2.0, 2.0);
  cv::Mat page(big.rows + 100, big.cols + 100, CV_8UC3, cv::Scalar(239, 248, 250));
  big.copyTo(page(cv::Rect(50, 50, big.cols, big.rows)));
  const bv::Extraction& x = extractor.extract(page);
  EXPECT_FALSE(x.found) << "found at (" << x.corners[0].x << ", " << x.corners[0].y << ")";
}
