#include "vision/edge_refiner.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace baxter::vision {
namespace {

// Bilinear luminance at (x, y) of an 8-bit grey or 3-channel image (weights w for its channel
// order); the caller keeps (x, y) at least 1 px inside the image. Sampling the colour image directly
// spares converting the whole frame.
float sample(const cv::Mat& image, float x, float y, const LumaWeights& w) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  const uchar* r0 = image.ptr<uchar>(y0);
  const uchar* r1 = image.ptr<uchar>(y0 + 1);
  if (image.channels() == 1) {
    const float top = r0[x0] + fx * (r0[x0 + 1] - r0[x0]);
    const float bottom = r1[x0] + fx * (r1[x0 + 1] - r1[x0]);
    return top + fy * (bottom - top);
  }
  auto grey = [&w](const uchar* p) { return w.c0 * p[0] + w.c1 * p[1] + w.c2 * p[2]; };
  const int c0 = 3 * x0, c1 = 3 * (x0 + 1);
  const float top = grey(r0 + c0) + fx * (grey(r0 + c1) - grey(r0 + c0));
  const float bottom = grey(r1 + c0) + fx * (grey(r1 + c1) - grey(r1 + c0));
  return top + fy * (bottom - top);
}

constexpr float kStep = 0.5f;          // profile spacing, px
constexpr float kMinStep = 3.0f;       // grey levels per px: weaker steps are not the board's edge
constexpr int kMinPointsPerSide = 5;  // of 24: a glare patch may wash out most of a side
constexpr float kMaxResidual = 1.0f;
constexpr float kStubSpan = 0.5f;      // of a side: its edge points spanning less are a stub  // px: a point further from its side's line is an outlier

// Fits a line (vx, vy, x0, y0) to the points robustly: Huber, then again without the points further
// than kMaxResidual from it (a glare patch's rim crossing a side gives steps off the board's edge)
// while enough remain.
cv::Vec4f fit_side(std::vector<cv::Point2f>& points) {
  cv::Vec4f line;
  cv::fitLine(points, line, cv::DIST_HUBER, 0, 0.01, 0.01);
  for (int round = 0; round < 2; ++round) {
    const auto far = [&line](const cv::Point2f& p) {
      return std::abs((p.x - line[2]) * line[1] - (p.y - line[3]) * line[0]) > kMaxResidual;
    };
    const auto outliers = std::count_if(points.begin(), points.end(), far);
    if (outliers == 0 || static_cast<int>(points.size() - outliers) < kMinPointsPerSide) break;
    points.erase(std::remove_if(points.begin(), points.end(), far), points.end());
    cv::fitLine(points, line, cv::DIST_HUBER, 0, 0.01, 0.01);
  }
  return line;
}

// The strongest grey-level step (either sign) across a line at p along unit normal n within
// +-radius px, with sub-pixel (parabolic) precision; false when none is clear.
bool any_step(const cv::Mat& image, cv::Point2f p, cv::Point2f n, float radius, const LumaWeights& w,
              cv::Point2f& found) {
  constexpr int kMax = 32;
  const int half = std::min(kMax / 2 - 1, static_cast<int>(std::ceil(radius / kStep)) + 2);
  float profile[kMax], magnitude[kMax];
  const int count = 2 * half + 1;
  for (int i = 0; i < count; ++i) {
    const float x = p.x + (i - half) * kStep * n.x, y = p.y + (i - half) * kStep * n.y;
    if (x < 1.f || y < 1.f || x > image.cols - 2.f || y > image.rows - 2.f) return false;
    profile[i] = sample(image, x, y, w);
  }
  int best = -1;
  for (int i = 2; i + 2 < count; ++i) {
    magnitude[i] = std::abs(profile[i + 2] - profile[i - 2]) / (4 * kStep);
    if (i >= 3 && i + 3 < count && (best < 0 || magnitude[i] > magnitude[best])) best = i;
  }
  if (best < 0 || magnitude[best] < kMinStep) return false;
  const float m0 = magnitude[best - 1], m1 = magnitude[best], m2 = magnitude[best + 1];
  if (m1 < m0 || m1 < m2) return false;
  const float denom = m0 - 2.f * m1 + m2;
  float offset = std::abs(denom) > 1e-6f ? 0.5f * (m0 - m2) / denom : 0.f;
  offset = std::clamp(offset, -1.f, 1.f);
  const float s = (best + offset - half) * kStep;
  found = cv::Point2f(p.x + s * n.x, p.y + s * n.y);
  return true;
}

cv::Point2f apply(const cv::Matx33d& h, double x, double y) {
  const cv::Vec3d q = h * cv::Vec3d(x, y, 1.0);
  return cv::Point2f(static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2]));
}

}  // namespace

EdgeRefiner::EdgeRefiner(int samples_per_side, const BoardLayout& layout)
    : samples_per_side_(samples_per_side), layout_(layout) {
  for (int side = 0; side < 4; ++side) {
    points_[side].reserve(samples_per_side);
    levels_[side].reserve(samples_per_side);
  }
  sorted_.reserve(4 * samples_per_side);
  profile_.reserve(512);
  magnitude_.reserve(512);
}

bool EdgeRefiner::edge_point(const cv::Mat& grey, cv::Point2f p, cv::Point2f n, double radius,
                             cv::Point2f& found, float& inside) {
  const int half = static_cast<int>(std::ceil(radius / kStep));
  const int count = 2 * half + 1;
  const float lo_x = 1.f, lo_y = 1.f;
  const float hi_x = grey.cols - 2.f, hi_y = grey.rows - 2.f;
  profile_.resize(count);
  // The part of the profile inside the image (a board a few pixels from the image border still has
  // its edge inside).
  int first = count, last = -1;
  for (int i = 0; i < count; ++i) {
    const float s = (i - half) * kStep;
    const float x = p.x + s * n.x, y = p.y + s * n.y;
    if (x < lo_x || y < lo_y || x > hi_x || y > hi_y) {
      if (last >= 0) break;
      continue;
    }
    if (first == count) first = i;
    last = i;
    profile_[i] = sample(grey, x, y, weights_);
  }
  if (last - first < 8) return false;
  // Central difference over +-1 px (2 samples each side), per px, signed: positive = brighter
  // outward. The board (#bbada0) is darker than the page around it (#faf8ef), so its edge is a
  // positive step; the tiles' edges just inside are mostly negative (light tiles) but positive for
  // dark ones, and further out the page may end against a background. The board's edge is therefore
  // the outermost strong positive local maximum within the search.
  magnitude_.assign(count, 0.f);
  float strongest = 0.f;
  for (int i = first + 2; i + 2 <= last; ++i) {
    magnitude_[i] = (profile_[i + 2] - profile_[i - 2]) / (4 * kStep);
  }
  for (int i = first + 3; i + 3 <= last; ++i)
    if (magnitude_[i] >= magnitude_[i - 1] && magnitude_[i] >= magnitude_[i + 1])
      strongest = std::max(strongest, magnitude_[i]);
  int best = -1;
  float best_mag = 0.f;
  for (int i = last - 3; i >= first + 3; --i) {
    const float m = magnitude_[i];
    if (m < kMinStep || m < 0.4f * strongest || m < magnitude_[i - 1] || m < magnitude_[i + 1]) continue;
    best = i;
    best_mag = m;
    break;
  }
  if (best < first + 3 || best + 3 > last || best_mag < kMinStep) return false;
  // A blurred edge (motion blur) is a plateau of near-equal steps, whose outermost sample is not its
  // middle: there the edge is the centroid of the plateau's steps; a sharp edge's peak is located
  // by a parabola through its three samples.
  int lo = best, hi = best;
  while (lo - 1 >= first + 2 && magnitude_[lo - 1] >= 0.8f * best_mag) --lo;
  while (hi + 1 <= last - 2 && magnitude_[hi + 1] >= 0.8f * best_mag) ++hi;
  float position = static_cast<float>(best);
  if (hi - lo > 4) {
    while (lo - 1 >= first + 2 && magnitude_[lo - 1] >= 0.5f * best_mag) --lo;
    while (hi + 1 <= last - 2 && magnitude_[hi + 1] >= 0.5f * best_mag) ++hi;
    float sum = 0.f, weighted = 0.f;
    for (int i = lo; i <= hi; ++i) {
      const float w = magnitude_[i] - 0.5f * best_mag;
      sum += w, weighted += w * i;
    }
    if (sum > 0.f) position = weighted / sum;
  } else {
    const float m0 = magnitude_[best - 1], m1 = magnitude_[best], m2 = magnitude_[best + 1];
    const float denom = m0 - 2.f * m1 + m2;
    float offset = 0.f;
    if (std::abs(denom) > 1e-6f) offset = 0.5f * (m0 - m2) / denom;
    if (offset < -1.f || offset > 1.f) offset = 0.f;
    position += offset;
  }
  const float s = (position - half) * kStep;
  found = cv::Point2f(p.x + s * n.x, p.y + s * n.y);
  // The board's side of the step, 2.5 px in (or as far as the profile goes).
  const int in = std::max(first, static_cast<int>(std::lround(position)) - static_cast<int>(2.5f / kStep));
  inside = profile_[in];
  return true;
}

bool EdgeRefiner::refine(const cv::Mat& image, double search_radius_px, Quad& quad, Channels channels) {
  CV_Assert(image.type() == CV_8UC1 || image.type() == CV_8UC3);
  weights_ = luma_weights(channels);
  double shortest = 1e300;
  for (int i = 0; i < 4; ++i) shortest = std::min(shortest, cv::norm(quad[(i + 1) % 4] - quad[i]));
  Quad q = quad;
  // Two passes: the second searches around the lines of the first.
  if (!refine_pass(image, search_radius_px, q)) return false;
  if (!refine_pass(image, std::min(search_radius_px, 3.0), q)) return false;
  for (int i = 0; i < 4; ++i) {
    // A corner that moved further than this belongs to a different edge (an outline whose corner a
    // glare patch cut off is allowed to grow it back).
    if (cv::norm(q[i] - quad[i]) > 0.12 * shortest + 4.0 * search_radius_px) return false;
  }
  quad = q;
  return true;
}

bool EdgeRefiner::refine_pass(const cv::Mat& grey, double search_radius_px, Quad& quad) {
  cv::Point2f centre(0.f, 0.f);
  for (const auto& c : quad) centre += c;
  centre *= 0.25f;
  sorted_.clear();
  for (int side = 0; side < 4; ++side) {
    const cv::Point2f a = quad[side];
    const cv::Point2f b = quad[(side + 1) % 4];
    const cv::Point2f d = b - a;
    const float len = std::hypot(d.x, d.y);
    if (len < 8.f) return false;
    cv::Point2f n(-d.y / len, d.x / len);
    const cv::Point2f mid = 0.5f * (a + b);
    if ((mid - centre).dot(n) < 0) n = -n;  // outward
    auto& points = points_[side];
    auto& levels = levels_[side];
    points.clear();
    levels.clear();
    for (int k = 0; k < samples_per_side_; ++k) {
      // The side between 6% and 94% of its length: clear of the rounded corners (2% of the side).
      const float t = 0.06f + 0.88f * (k + 0.5f) / samples_per_side_;
      cv::Point2f e;
      float inside = 0.f;
      if (edge_point(grey, a + t * d, n, search_radius_px, e, inside)) {
        points.push_back(e);
        levels.push_back(inside);
        sorted_.push_back(inside);
      }
    }
    if (static_cast<int>(points.size()) < kMinPointsPerSide) return false;
  }
  // Where a glare patch lies over a side, the board there is whitened and its step is the patch's
  // flank as much as the board's edge: those points are left out -- much brighter than the board just
  // inside its outline is on the whole (a board exposed near white is not) -- while enough of the side
  // remain.
  std::nth_element(sorted_.begin(), sorted_.begin() + sorted_.size() / 2, sorted_.end());
  const float bright = 1.25f * sorted_[sorted_.size() / 2] + 6.f;
  std::array<cv::Vec4f, 4> lines;  // (vx, vy, x0, y0) per side i: corner i -> corner i+1
  for (int side = 0; side < 4; ++side) {
    auto& points = points_[side];
    const auto& levels = levels_[side];
    // (Too few left: the kMinPointsPerSide least whitened of them.)
    int kept = 0;
    for (const float level : levels) kept += level < bright;
    float limit = bright;
    if (kept < kMinPointsPerSide) {
      side_levels_ = levels;
      std::nth_element(side_levels_.begin(), side_levels_.begin() + (kMinPointsPerSide - 1), side_levels_.end());
      limit = std::nextafter(side_levels_[kMinPointsPerSide - 1], 1e9f);
    }
    size_t j = 0;
    for (size_t i = 0; i < points.size(); ++i)
      if (levels[i] < limit) points[j++] = points[i];
    points.resize(j);  // j >= kMinPointsPerSide: the limit keeps at least that many
    lines[side] = fit_side(points);
  }
  // A side of which only a stub is clear of a glare patch gives its direction poorly (and the patch's
  // flank tilts it): its direction is taken from the board's lines parallel to it instead.
  for (int side = 0; side < 4; ++side) {
    const cv::Point2f a = quad[side], d = quad[(side + 1) % 4] - quad[side];
    const float len2 = d.dot(d);
    float t_min = 1.f, t_max = 0.f;
    for (const auto& p : points_[side]) {
      const float t = (p - a).dot(d) / len2;
      t_min = std::min(t_min, t), t_max = std::max(t_max, t);
    }
    if (t_max - t_min < kStubSpan) stub_direction(grey, quad, side, lines);
  }
  Quad refined;
  for (int i = 0; i < 4; ++i) {
    // Corner i is where side i-1 (ending at i) meets side i (starting at i).
    const cv::Vec4f& l1 = lines[(i + 3) % 4];
    const cv::Vec4f& l2 = lines[i];
    const double cross = static_cast<double>(l1[0]) * l2[1] - static_cast<double>(l1[1]) * l2[0];
    if (std::abs(cross) < 0.2) return false;  // nearly parallel neighbouring sides
    const double dx = l2[2] - l1[2], dy = l2[3] - l1[3];
    const double t = (dx * l2[1] - dy * l2[0]) / cross;
    refined[i] = cv::Point2f(static_cast<float>(l1[2] + t * l1[0]),
                             static_cast<float>(l1[3] + t * l1[1]));
  }
  quad = refined;
  return true;
}

void EdgeRefiner::stub_direction(const cv::Mat& image, const Quad& quad, int side,
                                 std::array<cv::Vec4f, 4>& lines) {
  // Board coordinates: (0, 0) the top-left corner, (1, 1) the bottom-right; side 0 is y = 0, 1 is
  // x = 1, 2 is y = 1, 3 is x = 0. The lines parallel to the side are the cells' edges (and the
  // opposite side): their directions, against where they lie, extrapolate to the side's.
  const cv::Point2f src[4] = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}};
  const cv::Point2f dst[4] = {quad[0], quad[1], quad[2], quad[3]};
  const cv::Matx33d h(cv::getPerspectiveTransform(src, dst));
  const bool horizontal = side % 2 == 0;
  const double at = side == 0 || side == 3 ? 0.0 : 1.0;
  const auto board = [horizontal](double along, double across) {
    return horizontal ? cv::Point2d(along, across) : cv::Point2d(across, along);
  };
  // Reference direction: the side's own, along increasing board x (or y).
  cv::Point2f ref = apply(h, board(1.0, at).x, board(1.0, at).y) - apply(h, board(0.0, at).x, board(0.0, at).y);
  ref *= 1.f / std::hypot(ref.x, ref.y);
  const auto angle = [&ref](cv::Point2f v) {
    if (v.dot(ref) < 0.f) v = -v;
    return std::atan2(static_cast<double>(ref.x) * v.y - static_cast<double>(ref.y) * v.x,
                      static_cast<double>(ref.dot(v)));
  };
  double sc = 0, st = 0, scc = 0, sct = 0;
  int n = 0;
  const auto add = [&](double c, double theta) {
    sc += c, st += theta, scc += c * c, sct += c * theta, ++n;
  };
  const int opposite = (side + 2) % 4;
  add(1.0 - at, angle(cv::Point2f(lines[opposite][0], lines[opposite][1])));
  for (int k = 0; k < 4; ++k) {
    for (const double c : {layout_.cell_start(k), layout_.cell_start(k) + layout_.cell_size()}) {
      if (std::abs(c - at) < 0.2) continue;  // under the same patch, most likely
      side_stub_.clear();
      for (int cell = 0; cell < 4; ++cell) {
        for (int i = 0; i < 4; ++i) {
          const double along = layout_.cell_start(cell) + layout_.cell_size() * (0.2 + 0.2 * i);
          const cv::Point2d b = board(along, c);
          const cv::Point2f p = apply(h, b.x, b.y);
          const cv::Point2d b2 = board(along, c + 0.01);
          cv::Point2f normal = apply(h, b2.x, b2.y) - p;
          normal *= 1.f / std::hypot(normal.x, normal.y);
          cv::Point2f e;
          if (any_step(image, p, normal, 2.5f, weights_, e)) side_stub_.push_back(e);
        }
      }
      if (side_stub_.size() < 10) continue;
      const cv::Vec4f line = fit_side(side_stub_);
      if (side_stub_.size() < 10) continue;
      add(c, angle(cv::Point2f(line[0], line[1])));
    }
  }
  if (n < 3) return;
  const double det = n * scc - sc * sc;
  if (std::abs(det) < 1e-9) return;
  const double slope = (n * sct - sc * st) / det;
  const double theta = (st - slope * sc) / n + slope * at;
  const float c = static_cast<float>(std::cos(theta)), s = static_cast<float>(std::sin(theta));
  const cv::Point2f dir(c * ref.x - s * ref.y, s * ref.x + c * ref.y);
  // Through the stub's points.
  cv::Point2f centroid(0.f, 0.f);
  for (const auto& p : points_[side]) centroid += p;
  centroid *= 1.f / static_cast<float>(points_[side].size());
  const float sign = dir.dot(cv::Point2f(lines[side][0], lines[side][1])) < 0.f ? -1.f : 1.f;
  lines[side] = cv::Vec4f(sign * dir.x, sign * dir.y, centroid.x, centroid.y);
}

}  // namespace baxter::vision
