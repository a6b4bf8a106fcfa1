#include "control/swipe/reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace baxter::control {
namespace {

// 0 -> 0, 1 -> 1 with zero slope at both ends: waypoints are reached at rest in the approach,
// descent and lift, so the tip does not overshoot into the glass.
double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

}  // namespace

SwipeTaskSettings SwipeTaskSettings::timed(double approach_s, double descend_s, double contact_s, double lift_s,
                                           double hold_s, double knot_s) const {
  if (!(knot_s > 0) || !std::isfinite(knot_s)) throw std::invalid_argument("SwipeTaskSettings::timed: knot_s must be > 0");
  const double phases[5] = {approach_s, descend_s, contact_s, lift_s, hold_s};
  const char* names[5] = {"approach_s", "descend_s", "contact_s", "lift_s", "hold_s"};
  int knots[5];
  for (int i = 0; i < 5; ++i) {
    if (!(phases[i] > 0) || !std::isfinite(phases[i])) {
      throw std::invalid_argument(std::string("SwipeTaskSettings::timed: ") + names[i] + " must be > 0 and finite");
    }
    knots[i] = std::max(1, static_cast<int>(std::lround(phases[i] / knot_s)));
  }
  SwipeTaskSettings s = *this;
  s.knot_hover = knots[0];
  s.knot_touch_start = s.knot_hover + knots[1];
  s.knot_touch_end = s.knot_touch_start + knots[2];
  s.knot_lift = s.knot_touch_end + knots[3];
  s.horizon = s.knot_lift + knots[4];
  return s;
}

std::vector<Eigen::Vector3d> SwipeReference::polyline() const {
  std::vector<Eigen::Vector3d> p;
  for (const auto& w : waypoints) p.push_back(w.position);
  return p;
}

double SwipeReference::distance_to_contact_segment(const Eigen::Vector3d& p) const {
  return std::min(segment_distance(p, waypoints[1].position, waypoints[2].position),
                  segment_distance(p, waypoints[2].position, waypoints[3].position));
}

double SwipeReference::distance_to_polyline(const Eigen::Vector3d& p) const {
  double d = INFINITY;
  for (int i = 0; i + 1 < 5; ++i) d = std::min(d, segment_distance(p, waypoints[i].position, waypoints[i + 1].position));
  return d;
}

SwipeReference make_swipe_reference(const sim::ScreenFrame& screen, const BoardRect& board_in, game::Direction direction,
                                    const Eigen::Vector3d& start_tip, const SwipeTaskSettings& s) {
  const int N = s.horizon;
  if (N < 4) throw std::invalid_argument("SwipeTaskSettings.horizon must be >= 4");
  if (!(0 < s.knot_hover && s.knot_hover < s.knot_touch_start && s.knot_touch_start < s.knot_touch_end &&
        s.knot_touch_end < s.knot_lift && s.knot_lift <= N)) {
    throw std::invalid_argument(
        "SwipeTaskSettings: need 0 < knot_hover < knot_touch_start < knot_touch_end < knot_lift <= horizon");
  }
  if (s.dwell_start < 0 || s.dwell_end < 0 || s.dwell_start + s.dwell_end >= s.knot_touch_end - s.knot_touch_start) {
    throw std::invalid_argument("SwipeTaskSettings: need dwell_start, dwell_end >= 0 and dwell_start + dwell_end < "
                                "knot_touch_end - knot_touch_start (" +
                                std::to_string(s.knot_touch_end - s.knot_touch_start) + " knots of contact)");
  }
  if (!(s.swipe_length > 0) || !(s.hover_height > 0) || s.press_depth < 0) {
    throw std::invalid_argument("SwipeTaskSettings: swipe_length and hover_height must be > 0, press_depth >= 0");
  }
  const int d = static_cast<int>(direction);
  if (d < 0 || d > 3) throw std::invalid_argument("swipe direction must be 0..3");
  BoardRect board = board_in;
  if (board.x1 < 0) board.x1 = screen.width_px;
  if (board.y1 < 0) board.y1 = screen.height_px;
  if (!(board.x0 < board.x1 && board.y0 < board.y1)) throw std::invalid_argument("the board rectangle is empty");

  // Pixel geometry: centre of the board, direction in pixels (y down), length within the board.
  const double px_per_m = screen.width_px / (2 * screen.half_width);
  const Eigen::Vector2d center((board.x0 + board.x1) / 2, (board.y0 + board.y1) / 2);
  const Eigen::Vector2d dir_px[4] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};
  const Eigen::Vector2d v = dir_px[d];
  const double extent_px = v.x() != 0 ? board.x1 - board.x0 : board.y1 - board.y0;
  const double length_px = std::min(s.swipe_length * px_per_m, s.max_board_fraction * extent_px);

  SwipeReference r;
  r.direction = direction;
  r.screen = screen;
  r.start_tip = start_tip;
  r.press_depth = s.press_depth;
  r.start_px = center - 0.5 * length_px * v;
  r.end_px = center + 0.5 * length_px * v;
  const Eigen::Vector3d touch_start = screen.pixel_to_world(r.start_px.x(), r.start_px.y(), -s.press_depth);
  const Eigen::Vector3d touch_end = screen.pixel_to_world(r.end_px.x(), r.end_px.y(), -s.press_depth);
  const Eigen::Vector3d hover = screen.pixel_to_world(r.start_px.x(), r.start_px.y(), s.hover_height);
  const Eigen::Vector3d lift = screen.pixel_to_world(r.end_px.x(), r.end_px.y(), s.hover_height);
  const int knot_mid = (s.knot_touch_start + s.dwell_start + s.knot_touch_end - s.dwell_end) / 2;
  r.waypoints = {Waypoint{"hover above start", hover, s.knot_hover},
                 Waypoint{"touch start", touch_start, s.knot_touch_start},
                 Waypoint{"midway", 0.5 * (touch_start + touch_end), knot_mid},
                 Waypoint{"touch end", touch_end, s.knot_touch_end},
                 Waypoint{"lift off", lift, s.knot_lift}};

  r.tip.resize(N + 1);
  r.phase.resize(N + 1);
  for (int t = 0; t <= N; ++t) {
    auto frac = [t](int a, int b) { return static_cast<double>(t - a) / (b - a); };
    if (t <= s.knot_hover) {
      r.phase[t] = SwipePhase::kApproach;
      r.tip[t] = start_tip + smoothstep(frac(0, s.knot_hover)) * (hover - start_tip);
    } else if (t < s.knot_touch_start) {
      r.phase[t] = SwipePhase::kDescend;
      r.tip[t] = hover + smoothstep(frac(s.knot_hover, s.knot_touch_start)) * (touch_start - hover);
    } else if (t <= s.knot_touch_end) {
      // Touch start .. touch end: one smooth drag through the midway point (on the line, at half time),
      // between the dwells on its ends.
      r.phase[t] = SwipePhase::kContact;
      const int a = s.knot_touch_start + s.dwell_start, b = s.knot_touch_end - s.dwell_end;
      r.tip[t] = touch_start + smoothstep(std::clamp(frac(a, b), 0.0, 1.0)) * (touch_end - touch_start);
    } else if (t <= s.knot_lift) {
      r.phase[t] = SwipePhase::kLift;
      r.tip[t] = touch_end + smoothstep(frac(s.knot_touch_end, s.knot_lift)) * (lift - touch_end);
    } else {
      r.phase[t] = SwipePhase::kHold;
      r.tip[t] = lift;
    }
  }
  return r;
}

}  // namespace baxter::control
