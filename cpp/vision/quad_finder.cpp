#include "vision/quad_finder.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace baxter::vision {

QuadFinder::QuadFinder(const ExtractorOptions& options) : options_(options) {
  kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  contours_.reserve(256);
  hull_.reserve(256);
  poly_.reserve(16);
  scored_.reserve(64);
}

int QuadFinder::find(const cv::Mat& grey, std::vector<Quad>& candidates) {
  candidates.clear();
  scored_.clear();
  cv::GaussianBlur(grey, blurred_, cv::Size(5, 5), 0.0);
  cv::Canny(blurred_, edges_, options_.canny_low, options_.canny_high, 3, false);
  cv::dilate(edges_, dilated_, kernel_);
  cv::findContours(dilated_, contours_, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  const double image_area = static_cast<double>(grey.rows) * grey.cols;
  const double min_area = options_.min_area_fraction * image_area;
  const double max_area = options_.max_area_fraction * image_area;
  for (const auto& contour : contours_) {
    if (contour.size() < 4) continue;
    const cv::Rect box = cv::boundingRect(contour);
    if (static_cast<double>(box.area()) < min_area) continue;
    cv::convexHull(contour, hull_);
    const double area = cv::contourArea(hull_);
    if (area < min_area || area > max_area) continue;
    const double perimeter = cv::arcLength(hull_, true);
    bool ok = false;
    for (double eps : {0.02, 0.035, 0.05}) {
      cv::approxPolyDP(hull_, poly_, eps * perimeter, true);
      if (poly_.size() == 4) {
        ok = true;
        break;
      }
      if (poly_.size() < 4) break;
    }
    if (!ok) continue;
    // The polygon must fill its hull: a rounded square does, a triangle-ish blob does not.
    const std::array<cv::Point2f, 4> pts = {cv::Point2f(poly_[0]), cv::Point2f(poly_[1]),
                                            cv::Point2f(poly_[2]), cv::Point2f(poly_[3])};
    const Quad q = order_corners(pts);
    if (!is_convex(q)) continue;
    const double qa = quad_area(q);
    if (qa < 0.85 * area || qa > 1.15 * area) continue;
    if (side_ratio(q) < options_.min_side_ratio) continue;
    scored_.emplace_back(qa, q);
  }
  std::sort(scored_.begin(), scored_.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  // Drop near-duplicates (the inner and outer outline of one dilated edge).
  for (const auto& [area, q] : scored_) {
    bool duplicate = false;
    for (const auto& kept : candidates) {
      double worst = 0.0;
      for (int i = 0; i < 4; ++i) {
        const cv::Point2f d = kept[i] - q[i];
        worst = std::max(worst, static_cast<double>(std::hypot(d.x, d.y)));
      }
      if (worst < 0.03 * std::sqrt(area)) duplicate = true;
    }
    if (!duplicate) candidates.push_back(q);
    if (static_cast<int>(candidates.size()) >= options_.max_candidates) break;
  }
  return static_cast<int>(candidates.size());
}

}  // namespace baxter::vision
