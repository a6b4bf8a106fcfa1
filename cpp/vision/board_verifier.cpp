#include "vision/board_verifier.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace baxter::vision {
namespace {

constexpr int kSide = 96;           // rectified size for verification: small, the check is statistical
constexpr float kClipped = 250.f;   // mean of the channels at or above this: clipped to white
// Acceptance (measured on viewing-pose renders and the original game's screenshots under gain
// 0.6-1.4, white balance, one saturating glare patch, 7 px motion blur; a wrong quadrilateral -- the
// page around the board, a screen, a part of the board -- puts some "gaps" on tiles or text):
constexpr int kMinValidSegments = 20;          // half the gaps must be unclipped
constexpr double kMinUniformSegments = 0.7;    // of the valid segments
constexpr double kMinUniformFraction = 0.75;   // of the unclipped gap pixels
constexpr int kMinContrastingCells = 12;       // of 16 (in proportion when some are clipped)
constexpr int kMinSeenCells = 10;              // cells not mostly clipped
constexpr int kMinGlarePixels = kSide * kSide / 50;  // clipped: a glare patch worth a second look
constexpr int kGlareGrowth = 7;                // px of the rectified board the clipped pixels grow by
constexpr double kMinDistinctSegments = 0.7;   // of the valid segments

float median_of(std::vector<float>& v) {
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

float brightness(const cv::Vec3f& p) { return (p[0] + p[1] + p[2]) / 3.f; }

template <class A, class B>
double colour_distance(const A& a, const B& b) {
  const double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
  return std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

}  // namespace

cv::Vec3f BoardVerifier::segment_median(bool horizontal, int line, int a, int b) {
  cv::Vec3f out(-1.f, -1.f, -1.f);
  for (int ch = 0; ch < 3; ++ch) {
    channel_.clear();
    int clipped = 0;
    for (int t = a; t <= b; ++t) {
      const cv::Vec3b& p = horizontal ? warped_.at<cv::Vec3b>(line, t) : warped_.at<cv::Vec3b>(t, line);
      if (horizontal ? clipped_.at<uchar>(line, t) : clipped_.at<uchar>(t, line)) {
        ++clipped;
        continue;
      }
      channel_.push_back(p[ch]);
    }
    if (2 * clipped > b - a + 1) return cv::Vec3f(-1.f, -1.f, -1.f);
    out[ch] = median_of(channel_);
  }
  return out;
}

BoardVerifier::BoardVerifier(const BoardLayout& layout) : layout_(layout) {
  warped_.create(kSide, kSide, CV_8UC3);
  clipped_.create(kSide, kSide, CV_8U);
  glare_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * kGlareGrowth + 1, 2 * kGlareGrowth + 1));
  gap_pixels_.reserve(10 * kSide);
  segment_ends_.reserve(40);
  segment_mid_.reserve(40);
  segment_level_.reserve(40);
  channel_.reserve(10 * kSide);
}

Verdict BoardVerifier::verify(const cv::Mat& image, const Quad& quad) {
  const cv::Point2f dst[4] = {{0.f, 0.f}, {float(kSide), 0.f}, {float(kSide), float(kSide)},
                              {0.f, float(kSide)}};
  const cv::Point2f src[4] = {quad[0], quad[1], quad[2], quad[3]};
  const cv::Mat h = cv::getPerspectiveTransform(src, dst);
  cv::warpPerspective(image, warped_, h, warped_.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  for (int y = 0; y < kSide; ++y) {
    const cv::Vec3b* in = warped_.ptr<cv::Vec3b>(y);
    uchar* out = clipped_.ptr<uchar>(y);
    for (int x = 0; x < kSide; ++x) out[x] = brightness(cv::Vec3f(in[x][0], in[x][1], in[x][2])) >= kClipped ? 255 : 0;
  }
  Verdict v = check(false);
  // A glare patch whitens the board well beyond the pixels it clips: gaps and cells in its flank
  // look alike. When a patch clips a good part of the board, a board that fails is looked at again
  // without the patch's neighbourhood (the clipped pixels grown by a few cells' gaps), as missing data.
  const int clipped = cv::countNonZero(clipped_);
  if (!v.is_board && clipped >= kMinGlarePixels) {
    cv::dilate(clipped_, clipped_, glare_kernel_);
    Verdict again = check(true);
    if (again.is_board) return again;
  }
  return v;
}

Verdict BoardVerifier::check(bool glare) {
  Verdict v;

  // Gap pixels: the centre lines of the 5 horizontal and 5 vertical gaps, between the cells only
  // (the crossings are where neighbouring tiles' glow gathers). Clipped pixels are left out.
  gap_pixels_.clear();
  segment_ends_.clear();
  segment_mid_.clear();
  for (int k = 0; k <= 4; ++k) {
    const int g = std::clamp(static_cast<int>(layout_.gap_centre(k) * kSide), 0, kSide - 1);
    for (int c = 0; c < 4; ++c) {
      const int a = static_cast<int>(std::ceil(layout_.cell_start(c) * kSide)) + 1;
      const int b = static_cast<int>((layout_.cell_start(c) + layout_.cell_size()) * kSide) - 1;
      for (int horizontal = 0; horizontal < 2; ++horizontal) {
        const size_t start = gap_pixels_.size();
        for (int t = a; t <= b; ++t) {
          const cv::Vec3b& p = horizontal ? warped_.at<cv::Vec3b>(g, t) : warped_.at<cv::Vec3b>(t, g);
          const bool clipped = horizontal ? clipped_.at<uchar>(g, t) : clipped_.at<uchar>(t, g);
          if (!clipped) gap_pixels_.push_back(cv::Vec3f(p[0], p[1], p[2]));
        }
        // A mostly clipped segment is dropped whole.
        if (2 * (gap_pixels_.size() - start) < static_cast<size_t>(b - a + 1)) gap_pixels_.resize(start);
        segment_ends_.push_back(static_cast<int>(gap_pixels_.size()));
        const float along = 0.5f * (a + b) / kSide, across = static_cast<float>(g) / kSide;
        segment_mid_.emplace_back(horizontal ? along : across, horizontal ? across : along);
      }
    }
  }
  // Each segment's median brightness (-1: clipped).
  segment_level_.assign(segment_ends_.size(), -1.f);
  int start = 0;
  for (size_t i = 0; i < segment_ends_.size(); ++i) {
    const int end = segment_ends_[i];
    if (end > start) {
      ++v.valid_segments;
      channel_.clear();
      for (int j = start; j < end; ++j) channel_.push_back(brightness(gap_pixels_[j]));
      segment_level_[i] = median_of(channel_);
    }
    start = end;
  }
  if (v.valid_segments < kMinValidSegments) {
    v.reason = "too much of the board is clipped to white";
    return v;
  }
  cv::Vec3f gap_median;
  for (int ch = 0; ch < 3; ++ch) {
    channel_.clear();
    for (const auto& p : gap_pixels_) channel_.push_back(p[ch]);
    gap_median[ch] = median_of(channel_);
  }
  const double grey = brightness(gap_median);
  if (grey < 20.0) {
    v.reason = "gaps too dark to be the board";
    return v;
  }
  // Uniform gaps, where the light may vary smoothly across the board (a glare patch's flank): most
  // gap pixels within 15 % of their segment's median, and most segments' medians within 10 % of
  // their neighbourhood's (the segments within 0.3 board sides).
  int close = 0;
  start = 0;
  for (size_t i = 0; i < segment_ends_.size(); ++i) {
    for (int j = start; j < segment_ends_[i]; ++j)
      if (std::abs(brightness(gap_pixels_[j]) - segment_level_[i]) < 0.15 * segment_level_[i] + 4.0) ++close;
    start = segment_ends_[i];
  }
  v.uniform_fraction = close / static_cast<double>(gap_pixels_.size());
  for (size_t i = 0; i < segment_ends_.size(); ++i) {
    if (segment_level_[i] < 0.f) continue;
    channel_.clear();
    for (size_t j = 0; j < segment_ends_.size(); ++j)
      if (segment_level_[j] >= 0.f && cv::norm(segment_mid_[j] - segment_mid_[i]) < 0.3f)
        channel_.push_back(segment_level_[j]);
    const double local = median_of(channel_);
    if (std::abs(segment_level_[i] - local) < 0.1 * local + 4.0) ++v.uniform_segments;
  }
  if (v.uniform_fraction < kMinUniformFraction || v.uniform_segments < kMinUniformSegments * v.valid_segments) {
    v.reason = "gaps are not uniform";
    return v;
  }
  // Cells stand out from the gaps: colour distance, not brightness (a 16 tile, #f59563, is about as
  // bright as the board).
  // Looking past a glare patch, cells mostly in its neighbourhood are left out (and the rest's mean
  // is of what is not); otherwise a clipped cell counts as white.
  const double distinct = std::max(6.0, 0.06 * grey);
  int seen_cells = 0;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const int x0 = static_cast<int>((layout_.cell_start(c) + 0.2 * layout_.cell_size()) * kSide);
      const int y0 = static_cast<int>((layout_.cell_start(r) + 0.2 * layout_.cell_size()) * kSide);
      const int w = std::max(1, static_cast<int>(0.6 * layout_.cell_size() * kSide));
      const cv::Rect cell(x0, y0, w, w);
      const int clipped = glare ? cv::countNonZero(clipped_(cell)) : 0;
      if (2 * clipped > w * w) continue;
      ++seen_cells;
      if (clipped > 0) cv::bitwise_not(clipped_(cell), unclipped_);
      const cv::Scalar m = clipped > 0 ? cv::mean(warped_(cell), unclipped_) : cv::mean(warped_(cell));
      if (colour_distance(m, gap_median) > distinct) ++v.contrasting_cells;
    }
  }
  if (seen_cells < kMinSeenCells || 16 * v.contrasting_cells < kMinContrastingCells * seen_cells) {
    v.reason = "cells do not stand out from the gaps";
    return v;
  }
  // Each gap differs from the cells on either side of it, along its length: a band just inside each
  // neighbouring cell, parallel to the gap, has a colour of its own. A quadrilateral that is not the
  // board -- one tile, a picture -- has "gaps" of the same stuff as its "cells".
  int valid = 0;
  for (int k = 0; k <= 4; ++k) {
    const int g = std::clamp(static_cast<int>(layout_.gap_centre(k) * kSide), 0, kSide - 1);
    for (int c = 0; c < 4; ++c) {
      const int a = static_cast<int>(std::ceil(layout_.cell_start(c) * kSide)) + 1;
      const int b = static_cast<int>((layout_.cell_start(c) + layout_.cell_size()) * kSide) - 1;
      for (int horizontal = 0; horizontal < 2; ++horizontal) {
        const cv::Vec3f gap = segment_median(horizontal, g, a, b);
        if (gap[0] < 0.f) continue;  // clipped
        ++valid;
        bool differs = true;
        // The cells before (k - 1) and after (k) gap k, 15 % of a cell in from their edges.
        for (const int cell : {k - 1, k}) {
          if (cell < 0 || cell > 3) continue;
          const double edge = cell == k ? layout_.cell_start(cell) + 0.15 * layout_.cell_size()
                                        : layout_.cell_start(cell) + 0.85 * layout_.cell_size();
          const int line = std::clamp(static_cast<int>(edge * kSide), 0, kSide - 1);
          const cv::Vec3f band = segment_median(horizontal, line, a, b);
          if (band[0] >= 0.f && colour_distance(band, gap) <= distinct) differs = false;
        }
        if (differs) ++v.distinct_segments;
      }
    }
  }
  if (v.distinct_segments < kMinDistinctSegments * valid) {
    v.reason = "gaps do not differ from the cells beside them";
    return v;
  }
  v.is_board = true;
  return v;
}

}  // namespace baxter::vision
