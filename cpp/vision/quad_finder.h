// Candidate quadrilaterals from edges: grey -> Gaussian blur -> Canny -> dilate (closes gaps the
// tiles' glow leaves in the board's outline) -> contours -> convex hull -> polygon approximation
// with 4 vertices, convex, not too skewed, of plausible area. Largest first.
#pragma once
#include <vector>

#include <opencv2/core.hpp>

#include "vision/extractor_options.h"
#include "vision/quad.h"

namespace baxter::vision {

class QuadFinder {
 public:
  explicit QuadFinder(const ExtractorOptions& options);

  // grey: the (possibly downscaled) 8-bit grey image. Candidates are in grey's pixel coordinates.
  // Returns the number of candidates written into `candidates` (cleared first).
  int find(const cv::Mat& grey, std::vector<Quad>& candidates);

 private:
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
