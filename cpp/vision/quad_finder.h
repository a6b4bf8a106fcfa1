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
  ExtractorOptions options_;
  cv::Mat blurred_, edges_, dilated_, kernel_;
  std::vector<std::vector<cv::Point>> contours_;
  std::vector<cv::Point> hull_, poly_;
  std::vector<std::pair<double, Quad>> scored_;
};

}  // namespace baxter::vision
