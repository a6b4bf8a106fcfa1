// Candidate quadrilaterals from edges: colour image -> Gaussian blur -> Canny on the three channels
// (OpenCV keeps, per pixel, the channel with the strongest gradient: the same edges whatever the
// channel order, and an edge between two colours of equal brightness still counts) -> dilate
// (closes gaps the tiles' glow leaves in the board's outline) -> contours -> convex hull -> polygon
// approximation with 4 vertices (or 5, one a cut-off corner, which is restored: a glare patch over a
// corner washes out the outline there, and the hull cuts across it), convex, not too skewed, of
// plausible area. Largest first.
//
// A first pass uses the Canny thresholds of the options; when it gives no candidate (a washed-out
// frame: the board's outline against the page can be a step of a dozen grey levels when the light
// saturates the page), a second pass uses thresholds `low_contrast_factor` times lower.
#pragma once
#include <vector>

#include <opencv2/core.hpp>

#include "vision/extractor_options.h"
#include "vision/quad.h"

namespace baxter::vision {

class QuadFinder {
 public:
  explicit QuadFinder(const ExtractorOptions& options);

  // image: the (possibly downscaled) 8-bit image, 3 channels in any order (or 1). Candidates are in
  // its pixel coordinates. `low_contrast`: use the second pass's thresholds. Returns the number of
  // candidates written into `candidates` (cleared first).
  int find(const cv::Mat& image, std::vector<Quad>& candidates, bool low_contrast = false);

 private:
  // A pentagon that is a square with one corner cut off (a glare patch): the square, whose restored
  // corner is where the cut's neighbours meet; false otherwise.
  static bool uncut_corner(const std::vector<cv::Point>& pentagon, std::array<cv::Point2f, 4>& quad);
  // Replaces q's corners by intersections of lines fitted to the contour along each side.
  void fit_sides(const std::vector<cv::Point>& contour, Quad& q);

  ExtractorOptions options_;
  std::vector<cv::Point2f> side_points_;
  cv::Mat blurred_, edges_, dilated_, kernel_;
  std::vector<std::vector<cv::Point>> contours_;
  std::vector<cv::Point> hull_, poly_;
  struct Scored {
    double area;
    Quad quad;
    int contour;  // index into contours_
  };
  std::vector<Scored> scored_;
};

}  // namespace baxter::vision
