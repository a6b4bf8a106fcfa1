#include "vision/quad.h"

#include <algorithm>
#include <cmath>

namespace baxter::vision {

Quad order_corners(const std::array<cv::Point2f, 4>& points) {
  cv::Point2f c(0.f, 0.f);
  for (const auto& p : points) c += p;
  c *= 0.25f;
  std::array<cv::Point2f, 4> sorted = points;
  // Angle measured with y down: increasing atan2 goes clockwise on screen.
  std::sort(sorted.begin(), sorted.end(), [&](const cv::Point2f& a, const cv::Point2f& b) {
    return std::atan2(a.y - c.y, a.x - c.x) < std::atan2(b.y - c.y, b.x - c.x);
  });
  int first = 0;
  for (int i = 1; i < 4; ++i)
    if (sorted[i].x + sorted[i].y < sorted[first].x + sorted[first].y) first = i;
  Quad q;
  for (int i = 0; i < 4; ++i) q[i] = sorted[(first + i) % 4];
  return q;
}

double side_ratio(const Quad& q) {
  double lo = 1e300, hi = 0.0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f d = q[(i + 1) % 4] - q[i];
    const double len = std::hypot(d.x, d.y);
    lo = std::min(lo, len);
    hi = std::max(hi, len);
  }
  return hi > 0.0 ? lo / hi : 0.0;
}

double quad_area(const Quad& q) {
  double twice = 0.0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f& a = q[i];
    const cv::Point2f& b = q[(i + 1) % 4];
    twice += static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y;
  }
  return 0.5 * std::abs(twice);
}

bool is_convex(const Quad& q) {
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(q[i].x) || !std::isfinite(q[i].y)) return false;
    const cv::Point2f a = q[(i + 1) % 4] - q[i];
    const cv::Point2f b = q[(i + 2) % 4] - q[(i + 1) % 4];
    const double cross = static_cast<double>(a.x) * b.y - static_cast<double>(a.y) * b.x;
    if (std::abs(cross) < 1e-6) return false;
    const int s = cross > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return true;
}

}  // namespace baxter::vision
