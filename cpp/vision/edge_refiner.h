// Sub-pixel refinement of a quadrilateral's corners from the image gradient along its sides.
//
// The board has rounded corners, so corner detectors (cornerSubPix) pull toward the rounding. Instead
// each side is sampled along its middle part, the strongest grey-level step across the side is found
// at each sample with sub-pixel (parabolic) precision, a line is fitted robustly (Huber, then again
// without the points more than a pixel off it) through those points, and the corners are the
// intersections of neighbouring lines. Clipped pixels are missing data, not edges: where a glare patch
// whitens the board just inside a side (much brighter than the board inside its outline elsewhere),
// that side's points there are left out while enough of them remain. A side of which only a stub is
// left (under half its length) is a line through the stub whose direction is the one the board's lines
// parallel to it -- the cells' edges, the opposite side -- extrapolate to (a stub's own direction,
// extrapolated over the whole side, moves the far corner by pixels).
#pragma once
#include <vector>

#include <opencv2/core.hpp>

#include "vision/board_layout.h"
#include "vision/channels.h"
#include "vision/quad.h"

namespace baxter::vision {

class EdgeRefiner {
 public:
  // samples_per_side: points along each side; search_radius_px: how far across the side to look.
  explicit EdgeRefiner(int samples_per_side = 24, const BoardLayout& layout = BoardLayout{});

  // Refines `quad` in place on the 8-bit grey (CV_8UC1) or colour (CV_8UC3, any channel order) image. Returns false (quad unchanged) when a side has
  // too few clear edge points or neighbouring lines are (nearly) parallel.
  // A colour image is sampled as luminance for its channel order.
  bool refine(const cv::Mat& image, double search_radius_px, Quad& quad, Channels channels = Channels::kBgr);

 private:
  // One pass: edge points within search_radius_px of each side, a line per side, the corners.
  bool refine_pass(const cv::Mat& image, double search_radius_px, Quad& quad);
  // Strongest step across the side at point p along unit normal n; false when it is too weak.
  // `inside`: the grey level just inside the board there.
  bool edge_point(const cv::Mat& grey, cv::Point2f p, cv::Point2f n, double radius,
                  cv::Point2f& found, float& inside);

  // Replaces the direction of `side`'s line by the one its parallel board lines (cell edges, the
  // opposite side) extrapolate to; unchanged when too few of them are clear.
  void stub_direction(const cv::Mat& image, const Quad& quad, int side, std::array<cv::Vec4f, 4>& lines);

  int samples_per_side_;
  BoardLayout layout_;
  std::vector<cv::Point2f> side_stub_;
  // Reused: no allocation per call in steady state. Per side: edge points, the grey level inside each.
  std::array<std::vector<cv::Point2f>, 4> points_;
  std::array<std::vector<float>, 4> levels_;
  std::vector<float> profile_, magnitude_, sorted_, side_levels_;
  LumaWeights weights_ = luma_weights(Channels::kBgr);
};

}  // namespace baxter::vision
