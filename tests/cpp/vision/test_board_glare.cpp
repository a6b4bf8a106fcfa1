// A specular glare patch over the board: one that washes out a corner, or a stretch of a side, of the
// board's outline leaves the board found with its corners where they are (the outline's cut corner
// restored, the whitened edge points left out); a patch on a page with no board is no board.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vision/board_extractor.h"
#include "vision/board_layout.h"
#include "vision/image_ops.h"

namespace bv = baxter::vision;

namespace {

constexpr int kBoard = 400;  // side of the flat board image, px

// A flat page with the 2048 board (the web game's colours: page #faf8ef, board #bbada0, empty cells
// #cdc1b4, a few 2 tiles #eee4da), the board's rounded corners 3 % of its side; BGR.
cv::Mat flat_page(std::array<cv::Point2f, 4>& board) {
  const int margin = 80;
  cv::Mat page(kBoard + 2 * margin, kBoard + 2 * margin, CV_8UC3, cv::Scalar(0xef, 0xf8, 0xfa));
  const auto rounded = [&page](cv::Rect r, int radius, cv::Scalar colour) {
    cv::rectangle(page, cv::Rect(r.x + radius, r.y, r.width - 2 * radius, r.height), colour, cv::FILLED);
    cv::rectangle(page, cv::Rect(r.x, r.y + radius, r.width, r.height - 2 * radius), colour, cv::FILLED);
    for (const cv::Point c : {cv::Point(r.x + radius, r.y + radius), cv::Point(r.x + r.width - radius - 1, r.y + radius),
                              cv::Point(r.x + radius, r.y + r.height - radius - 1),
                              cv::Point(r.x + r.width - radius - 1, r.y + r.height - radius - 1)})
      cv::circle(page, c, radius, colour, cv::FILLED, cv::LINE_AA);
  };
  rounded(cv::Rect(margin, margin, kBoard, kBoard), kBoard * 3 / 100, cv::Scalar(0xa0, 0xad, 0xbb));
  const bv::BoardLayout layout;
  const int cell = static_cast<int>(layout.cell_size() * kBoard);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const bool tile = (r * 5 + c * 3) % 7 == 0;
      rounded(cv::Rect(margin + static_cast<int>(layout.cell_start(c) * kBoard),
                       margin + static_cast<int>(layout.cell_start(r) * kBoard), cell, cell),
              cell / 20, tile ? cv::Scalar(0xda, 0xe4, 0xee) : cv::Scalar(0xb4, 0xc1, 0xcd));
    }
  const float m = static_cast<float>(margin), s = static_cast<float>(kBoard);
  board = {cv::Point2f(m, m), cv::Point2f(m + s, m), cv::Point2f(m + s, m + s), cv::Point2f(m, m + s)};
  return page;
}

// The page seen by a camera at a slant (640 x 400, the board about 170 px wide) on a table; `truth`:
// the board's corners there. Pixel centres are at integer coordinates in both images.
cv::Mat camera_view(const cv::Mat& page, const std::array<cv::Point2f, 4>& board, bv::Quad& truth) {
  const std::array<cv::Point2f, 4> to = {cv::Point2f(232.3f, 112.6f), cv::Point2f(401.1f, 118.2f),
                                         cv::Point2f(407.4f, 290.9f), cv::Point2f(226.8f, 284.5f)};
  const cv::Mat h = bv::perspective_transform(board, to);
  for (int i = 0; i < 4; ++i) truth[i] = to[i];
  return bv::warp_perspective(page, h, 640, 400, cv::Scalar(92, 120, 150));
}

// A white Gaussian patch of peak `amplitude` grey levels at `centre`, saturating.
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

double max_corner_error(const bv::Quad& a, const bv::Quad& b) {
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) worst = std::max(worst, static_cast<double>(cv::norm(a[i] - b[i])));
  return worst;
}

}  // namespace

TEST(BoardGlare, TheCleanViewIsFoundWhereTheBoardIs) {
  std::array<cv::Point2f, 4> board;
  bv::Quad truth;
  const cv::Mat image = camera_view(flat_page(board), board, truth);
  bv::BoardExtractor extractor;
  const bv::Extraction& e = extractor.extract(image);
  ASSERT_TRUE(e.found) << e.reason;
  EXPECT_LT(max_corner_error(e.corners, truth), 0.5);
}

TEST(BoardGlare, APatchWashingOutACornerLeavesTheBoardFoundWithItsCorners) {
  std::array<cv::Point2f, 4> board;
  bv::Quad truth;
  const cv::Mat clean = camera_view(flat_page(board), board, truth);
  const cv::Point2f centre = 0.25f * (truth[0] + truth[1] + truth[2] + truth[3]);
  const double side = cv::norm(truth[1] - truth[0]);
  bv::BoardExtractor extractor;
  for (int corner = 0; corner < 4; ++corner) {
    // A little inside the corner, clipping the outline for about a third of the side on either side
    // of it (the outline found is a pentagon).
    const cv::Point2f at = truth[corner] + 0.08f * (centre - truth[corner]);
    const bv::Extraction& e = extractor.extract(glare(clean, at, 0.14 * side, 600.0));
    ASSERT_TRUE(e.found) << "corner " << corner << ": " << e.reason;
    EXPECT_LT(max_corner_error(e.corners, truth), 1.0) << "corner " << corner;
  }
}

TEST(BoardGlare, APatchWashingOutPartOfASideLeavesTheBoardFoundWithItsCorners) {
  std::array<cv::Point2f, 4> board;
  bv::Quad truth;
  const cv::Mat clean = camera_view(flat_page(board), board, truth);
  const double side = cv::norm(truth[1] - truth[0]);
  bv::BoardExtractor extractor;
  for (int s = 0; s < 4; ++s) {
    const cv::Point2f at = 0.6f * truth[s] + 0.4f * truth[(s + 1) % 4];
    const bv::Extraction& e = extractor.extract(glare(clean, at, 0.1 * side, 600.0));
    ASSERT_TRUE(e.found) << "side " << s << ": " << e.reason;
    EXPECT_LT(max_corner_error(e.corners, truth), 1.0) << "side " << s;
  }
}

TEST(BoardGlare, APatchOnAPageWithoutABoardIsNoBoard) {
  bv::BoardExtractor extractor;
  for (const cv::Point2f at : {cv::Point2f(320.f, 200.f), cv::Point2f(150.f, 120.f), cv::Point2f(500.f, 300.f)}) {
    for (const double sigma : {15.0, 40.0, 80.0}) {
      const cv::Mat page(400, 640, CV_8UC3, cv::Scalar(0xef, 0xf8, 0xfa));
      const bv::Extraction& e = extractor.extract(glare(page * 0.8, at, sigma, 400.0));
      EXPECT_FALSE(e.found) << "at (" << at.x << ", " << at.y << "), sigma " << sigma;
    }
  }
}
