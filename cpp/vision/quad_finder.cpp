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
  side_points_.reserve(1024);
  scored_.reserve(64);
}

void QuadFinder::fit_sides(const std::vector<cv::Point>& contour, Quad& q) {
  // The polygon's vertices are contour points somewhere in the rounded corners, so a side from vertex
  // to vertex can be skewed by pixels; a line fitted to the contour points along the middle of each
  // side is not. Neighbouring lines meet in the (virtual, sharp) corners.
  std::array<cv::Vec4f, 4> lines;
  for (int side = 0; side < 4; ++side) {
    const cv::Point2f a = q[side], b = q[(side + 1) % 4];
    const cv::Point2f d = b - a;
    const float len2 = d.dot(d);
    const float len = std::sqrt(len2);
    side_points_.clear();
    for (const cv::Point& p : contour) {
      const cv::Point2f r = cv::Point2f(p) - a;
      const float t = r.dot(d) / len2;
      // Contour points are run ends (CHAIN_APPROX_SIMPLE): a straight side's ends lie just inside
      // the rounded corners (2% of the side), so keep 4%..96%.
      if (t < 0.04f || t > 0.96f) continue;
      const float off = std::abs(r.x * d.y - r.y * d.x) / len;
      if (off < 0.03f * len + 2.f) side_points_.emplace_back(p);
    }
    float t_min = 1.f, t_max = 0.f;
    for (const auto& p : side_points_) {
      const float t = (p - a).dot(d) / len2;
      t_min = std::min(t_min, t), t_max = std::max(t_max, t);
    }
    if (side_points_.size() < 2 || t_max - t_min < 0.3f) return;  // keep the polygon's own corners
    cv::fitLine(side_points_, lines[side], cv::DIST_HUBER, 0, 0.01, 0.01);
  }
  Quad fitted;
  for (int i = 0; i < 4; ++i) {
    const cv::Vec4f& l1 = lines[(i + 3) % 4];
    const cv::Vec4f& l2 = lines[i];
    const double cross = static_cast<double>(l1[0]) * l2[1] - static_cast<double>(l1[1]) * l2[0];
    if (std::abs(cross) < 0.2) return;
    const double t = ((l2[2] - l1[2]) * l2[1] - (l2[3] - l1[3]) * l2[0]) / cross;
    fitted[i] = cv::Point2f(static_cast<float>(l1[2] + t * l1[0]), static_cast<float>(l1[3] + t * l1[1]));
    if (cv::norm(fitted[i] - q[i]) > 0.1 * std::sqrt(quad_area(q))) return;
  }
  q = fitted;
}

namespace {

// Interior angle (degrees) at b of the polygon ... a, b, c ...
double interior_angle(const cv::Point2f& a, const cv::Point2f& b, const cv::Point2f& c) {
  const cv::Point2f u = a - b, v = c - b;
  const double cosine = u.dot(v) / (cv::norm(u) * cv::norm(v) + 1e-12);
  return std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / CV_PI;
}

}  // namespace

bool QuadFinder::uncut_corner(const std::vector<cv::Point>& pentagon, std::array<cv::Point2f, 4>& quad) {
  // A square with one corner cut off (a glare patch washed it out, and with it the outline there):
  // the side of the cut lies across the corner, about 45 degrees to its neighbours, which, extended,
  // meet where the corner was. The cut is the side whose removal leaves the quadrilateral with the
  // squarest corners (a cut may be longer than what is left of a side next to it).
  double longest = 0.0;
  for (int i = 0; i < 5; ++i) longest = std::max(longest, cv::norm(pentagon[(i + 1) % 5] - pentagon[i]));
  double best_score = 1e300;
  for (int cut = 0; cut < 5; ++cut) {
    const cv::Point2f a0(pentagon[(cut + 4) % 5]), a1(pentagon[cut]);          // the side before the cut
    const cv::Point2f b0(pentagon[(cut + 1) % 5]), b1(pentagon[(cut + 2) % 5]);  // the side after it
    if (cv::norm(b0 - a1) > 0.8 * longest) continue;  // a cut leaves part of both its neighbours
    const cv::Point2f da = a1 - a0, db = b1 - b0;
    const double cross = static_cast<double>(da.x) * db.y - static_cast<double>(da.y) * db.x;
    if (std::abs(cross) < 0.2 * cv::norm(da) * cv::norm(db)) continue;  // nearly parallel: not a corner
    const double t = ((b0.x - a0.x) * static_cast<double>(db.y) - (b0.y - a0.y) * static_cast<double>(db.x)) / cross;
    if (t < 1.0) continue;  // the corner lies beyond the cut, not behind it
    std::array<cv::Point2f, 4> q;
    int k = 0;
    for (int i = 0; i < 5; ++i) {
      if (i == cut) {
        q[k++] = a0 + static_cast<float>(t) * da;
      } else if (i != (cut + 1) % 5) {
        q[k++] = cv::Point2f(pentagon[i]);
      }
    }
    double score = 0.0;
    for (int i = 0; i < 4; ++i)
      score = std::max(score, std::abs(interior_angle(q[(i + 3) % 4], q[i], q[(i + 1) % 4]) - 90.0));
    if (score < best_score) best_score = score, quad = q;
  }
  // Perspective (the calibration views tilt the camera by 0.25 rad) bends a corner by ~15 degrees.
  return best_score < 30.0;
}

int QuadFinder::find(const cv::Mat& image, std::vector<Quad>& candidates, bool low_contrast) {
  candidates.clear();
  scored_.clear();
  const double f = low_contrast ? options_.low_contrast_factor : 1.0;
  cv::GaussianBlur(image, blurred_, cv::Size(5, 5), 0.0);
  cv::Canny(blurred_, edges_, options_.canny_low / f, options_.canny_high / f, 3, false);
  cv::dilate(edges_, dilated_, kernel_);
  cv::findContours(dilated_, contours_, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  const double image_area = static_cast<double>(image.rows) * image.cols;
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
    // Coarser and coarser approximations until one has 4 vertices; a 5-vertex one on the way may be
    // the board with a corner cut off, and is a candidate too (restored).
    // A fine approximation first: a long cut across a corner can merge with a side at 0.02.
    for (double eps : {0.01, 0.02, 0.035, 0.05}) {
      cv::approxPolyDP(hull_, poly_, eps * perimeter, true);
      if (poly_.size() < 4) break;
      std::array<cv::Point2f, 4> pts;
      const bool restored = poly_.size() == 5;
      if (poly_.size() == 4) {
        for (int i = 0; i < 4; ++i) pts[i] = cv::Point2f(poly_[i]);
      } else if (!restored || !uncut_corner(poly_, pts)) {
        continue;
      }
      // The polygon must fill its hull: a rounded square does, a triangle-ish blob does not (a
      // restored corner adds what the cut took).
      const Quad q = order_corners(pts);
      const double qa = quad_area(q);
      if (is_convex(q) && qa >= 0.85 * area && qa <= (restored ? 1.35 : 1.15) * area &&
          side_ratio(q) >= options_.min_side_ratio)
        scored_.push_back({qa, q, static_cast<int>(&contour - contours_.data())});
      if (poly_.size() == 4 && eps >= 0.02) break;
    }
  }
  std::sort(scored_.begin(), scored_.end(),
            [](const Scored& a, const Scored& b) { return a.area > b.area; });
  // Drop near-duplicates (the inner and outer outline of one dilated edge); fit the sides of the rest.
  for (Scored& c : scored_) {
    bool duplicate = false;
    for (const auto& kept : candidates) {
      double worst = 0.0;
      for (int i = 0; i < 4; ++i) worst = std::max(worst, cv::norm(kept[i] - c.quad[i]));
      if (worst < 0.03 * std::sqrt(c.area)) duplicate = true;
    }
    if (duplicate) continue;
    fit_sides(contours_[c.contour], c.quad);
    if (!is_convex(c.quad)) continue;
    candidates.push_back(c.quad);
    if (static_cast<int>(candidates.size()) >= options_.max_candidates) break;
  }
  return static_cast<int>(candidates.size());
}

}  // namespace baxter::vision
