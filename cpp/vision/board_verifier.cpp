#include "vision/board_verifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

namespace baxter::vision {
namespace {

constexpr int kSide = 96;  // rectified size for verification: small, the check is statistical
// The board colour #bbada0 as (B, G, R) chromaticity.
constexpr double kBoardB = 160.0 / 520.0, kBoardG = 173.0 / 520.0, kBoardR = 187.0 / 520.0;

float median_of(std::vector<float>& v) {
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

BoardVerifier::BoardVerifier(const ExtractorOptions& options, const BoardLayout& layout)
    : options_(options), layout_(layout) {
  warped_.create(kSide, kSide, CV_8UC3);
  gap_pixels_.reserve(10 * kSide);
  segment_ends_.reserve(40);
  channel_.reserve(10 * kSide);
}

Verdict BoardVerifier::verify(const cv::Mat& bgr, const Quad& quad) {
  Verdict v;
  const cv::Point2f dst[4] = {{0.f, 0.f}, {float(kSide), 0.f}, {float(kSide), float(kSide)},
                              {0.f, float(kSide)}};
  const cv::Point2f src[4] = {quad[0], quad[1], quad[2], quad[3]};
  const cv::Mat h = cv::getPerspectiveTransform(src, dst);
  cv::warpPerspective(bgr, warped_, h, warped_.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);

  // Gap pixels: the centre lines of the 5 horizontal and 5 vertical gaps, between the cells only
  // (the crossings are where neighbouring tiles' glow gathers).
  gap_pixels_.clear();
  segment_ends_.clear();
  for (int k = 0; k <= 4; ++k) {
    const int g = std::clamp(static_cast<int>(layout_.gap_centre(k) * kSide), 0, kSide - 1);
    for (int c = 0; c < 4; ++c) {
      const int a = static_cast<int>(std::ceil(layout_.cell_start(c) * kSide)) + 1;
      const int b = static_cast<int>((layout_.cell_start(c) + layout_.cell_size()) * kSide) - 1;
      for (int horizontal = 0; horizontal < 2; ++horizontal) {
        for (int t = a; t <= b; ++t) {
          const cv::Vec3b& p = horizontal ? warped_.at<cv::Vec3b>(g, t) : warped_.at<cv::Vec3b>(t, g);
          gap_pixels_.emplace_back(p[0], p[1], p[2]);
        }
        segment_ends_.push_back(static_cast<int>(gap_pixels_.size()));
      }
    }
  }
  cv::Vec3f gap_median;
  for (int ch = 0; ch < 3; ++ch) {
    channel_.clear();
    for (const auto& p : gap_pixels_) channel_.push_back(p[ch]);
    gap_median[ch] = median_of(channel_);
  }
  const double sum = gap_median[0] + gap_median[1] + gap_median[2];
  const double grey = sum / 3.0;
  if (grey < 20.0 || grey > 250.0) {
    v.reason = "gaps too dark or too bright to be the board";
    return v;
  }
  const double db = gap_median[0] / sum - kBoardB, dg = gap_median[1] / sum - kBoardG,
               dr = gap_median[2] / sum - kBoardR;
  v.colour_distance = std::sqrt(db * db + dg * dg + dr * dr);
  if (v.colour_distance > options_.colour_tolerance) {
    v.reason = "gaps are not the board's colour";
    return v;
  }
  // Uniform gaps: most gap pixels within 15% of the median grey, and nearly every one of the 40 gap
  // segments (between two cells, or a cell and the border) with its own median close to it. A wrong
  // quadrilateral -- the page around the board, a screen -- puts some "gaps" on tiles or text.
  int close = 0;
  for (const auto& p : gap_pixels_) {
    const double g = (p[0] + p[1] + p[2]) / 3.0;
    if (std::abs(g - grey) < 0.15 * grey + 4.0) ++close;
  }
  v.uniform_fraction = close / static_cast<double>(gap_pixels_.size());
  int start = 0, good_segments = 0;
  for (const int end : segment_ends_) {
    channel_.clear();
    for (int i = start; i < end; ++i) {
      const cv::Vec3f& p = gap_pixels_[i];
      channel_.push_back((p[0] + p[1] + p[2]) / 3.f);
    }
    if (!channel_.empty() && std::abs(median_of(channel_) - grey) < 0.1 * grey + 4.0) ++good_segments;
    start = end;
  }
  v.uniform_segments = good_segments;
  if (v.uniform_fraction < 0.75 || good_segments < 36) {
    if (std::getenv("BAXTER_VISION_DEBUG"))
      std::fprintf(stderr, "  gaps: uniform %.3f, segments %d\n", v.uniform_fraction, good_segments);
    v.reason = "gaps are not uniform";
    return v;
  }
  // Cells stand out from the gaps.
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const int x0 = static_cast<int>((layout_.cell_start(c) + 0.2 * layout_.cell_size()) * kSide);
      const int y0 = static_cast<int>((layout_.cell_start(r) + 0.2 * layout_.cell_size()) * kSide);
      const int w = std::max(1, static_cast<int>(0.6 * layout_.cell_size() * kSide));
      const cv::Scalar m = cv::mean(warped_(cv::Rect(x0, y0, w, w)));
      // Colour distance, not grey: a 16 tile (#f59563) is about as bright as the board.
      const double d0 = m[0] - gap_median[0], d1 = m[1] - gap_median[1], d2 = m[2] - gap_median[2];
      if (std::sqrt(d0 * d0 + d1 * d1 + d2 * d2) > std::max(6.0, 0.06 * grey)) ++v.contrasting_cells;
    }
  }
  if (v.contrasting_cells < 12) {
    v.reason = "cells do not stand out from the gaps";
    return v;
  }
  v.is_board = true;
  return v;
}

}  // namespace baxter::vision
