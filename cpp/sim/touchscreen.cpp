#include "sim/touchscreen.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/contact_force.h"

namespace baxter::sim {
namespace {

int geom_id(const mjModel* m, const std::string& name, const char* role) {
  int id = mj_name2id(m, mjOBJ_GEOM, name.c_str());
  if (id < 0) throw std::invalid_argument(std::string("touchscreen: the model has no ") + role + " geom '" + name + "'");
  return id;
}

}  // namespace

Touchscreen::Touchscreen(const mjModel* m, const std::string& tip_geom, const std::string& screen_geom,
                         int width_px, int height_px)
    : tip_geom_(geom_id(m, tip_geom, "stylus tip")),
      screen_geom_(geom_id(m, screen_geom, "screen")),
      width_px_(width_px),
      height_px_(height_px) {
  if (m->geom_type[screen_geom_] != mjGEOM_BOX) {
    throw std::invalid_argument("touchscreen: screen geom '" + screen_geom + "' must be a box");
  }
  if (width_px <= 0 || height_px <= 0) throw std::invalid_argument("touchscreen: pixel size must be positive");
  half_x_ = m->geom_size[3 * screen_geom_];
  half_y_ = m->geom_size[3 * screen_geom_ + 1];
  tip_radius_ = m->geom_rbound[tip_geom_];
  config_.board_x1 = width_px_;
  config_.board_y1 = height_px_;
}

void Touchscreen::set_config(const TouchscreenConfig& c) {
  TouchscreenConfig n = c;
  if (n.board_x1 < 0) n.board_x1 = width_px_;
  if (n.board_y1 < 0) n.board_y1 = height_px_;
  if (!(n.down_force > 0) || !(n.up_force > 0) || n.up_force > n.down_force) {
    throw std::invalid_argument("touchscreen: need 0 < up_force <= down_force");
  }
  if (!(n.unsafe_force > n.down_force)) throw std::invalid_argument("touchscreen: unsafe_force must exceed down_force");
  if (!(n.pixels_per_css_pixel > 0)) throw std::invalid_argument("touchscreen: pixels_per_css_pixel must be > 0");
  if (!(n.swipe_threshold_css >= 0)) throw std::invalid_argument("touchscreen: swipe_threshold_css must be >= 0");
  if (!(n.board_x0 < n.board_x1) || !(n.board_y0 < n.board_y1)) {
    throw std::invalid_argument("touchscreen: the board rectangle is empty");
  }
  config_ = n;
}

ScreenFrame Touchscreen::screen_frame(const mjModel* m, const mjData* d) const {
  return screen_frame_of_geom(m, d, screen_geom_, width_px_, height_px_);
}

bool operator==(const Touch& a, const Touch& b) {
  return a.index == b.index && a.time_down == b.time_down && a.time_up == b.time_up && a.x_down == b.x_down &&
         a.y_down == b.y_down && a.x_up == b.x_up && a.y_up == b.y_up && a.peak_force == b.peak_force &&
         a.samples == b.samples && a.started_on_board == b.started_on_board && a.ended_at_edge == b.ended_at_edge &&
         a.unsafe == b.unsafe && a.gesture == b.gesture;
}

int Touchscreen::gesture_of(double dx, double dy, double threshold) {
  double ax = std::abs(dx), ay = std::abs(dy);
  if (!(std::max(ax, ay) > threshold)) return kNoGesture;
  // As the original: absDx > absDy ? (dx > 0 ? right : left) : (dy > 0 ? down : up).
  return ax > ay ? (dx > 0 ? game::kRight : game::kLeft) : (dy > 0 ? game::kDown : game::kUp);
}

namespace {
// Times within this of each other are the same instant (the physics clock adds 2 ms a step).
constexpr double kSameInstant = 1e-9;
}  // namespace

void Touchscreen::set_panel(const TouchPanel& p) {
  auto check = [](bool ok, const char* what, double v) {
    if (!ok) throw std::invalid_argument(std::string("touch panel: ") + what + ", got " + std::to_string(v));
  };
  check(std::isfinite(p.report_hz) && p.report_hz >= 0, "report_hz must be finite and >= 0", p.report_hz);
  check(std::isfinite(p.latency_s) && p.latency_s >= 0, "latency_s must be finite and >= 0", p.latency_s);
  check(std::isfinite(p.jitter_px) && p.jitter_px >= 0, "jitter_px must be finite and >= 0", p.jitter_px);
  check(std::isfinite(p.down_force_scale) && p.down_force_scale > 0, "down_force_scale must be > 0",
        p.down_force_scale);
  check(p.drop_prob >= 0 && p.drop_prob <= 1, "drop_prob must be in [0, 1]", p.drop_prob);
  check(p.split_prob >= 0 && p.split_prob <= 1, "split_prob must be in [0, 1]", p.split_prob);
  panel_ = p;
  noise_ = SeededNoise(p.seed);
  touching_ = false;
  current_ = Touch{};
  reports_.clear();
  in_flight_.clear();
  clock_started_ = false;
}

void Touchscreen::drop_next_swipe(int n) {
  if (n < 0) throw std::invalid_argument("drop_next_swipe: n must be >= 0, got " + std::to_string(n));
  drops_pending_ += n;
}

void Touchscreen::update(const mjModel* m, const mjData* d, double time) {
  double force = 0, wx = 0, wy = 0;
  const ScreenFrame frame = d->ncon > 0 ? screen_frame(m, d) : ScreenFrame{};
  for_each_pair_force(m, d, tip_geom_, screen_geom_, [&](const mjContact& con, double fn) {
    const Eigen::Vector2d px = frame.world_to_pixel(Eigen::Map<const Eigen::Vector3d>(con.pos));
    force += fn;
    wx += fn * px[0];
    wy += fn * px[1];
  });
  double x = 0, y = 0;
  if (force > 0) {
    x = std::clamp(wx / force, 0.0, double(width_px_));
    y = std::clamp(wy / force, 0.0, double(height_px_));
    samples_.push_back({time, x, y, force});
  }
  if (panel_.exact()) {
    on_report({time, x, y, force});
    return;
  }
  if (!clock_started_ || time < last_time_ - kSameInstant) {  // the first step, or the clock was set back
    next_report_ = time;
    clock_started_ = true;
  }
  last_time_ = time;
  if (time >= next_report_ - kSameInstant) {
    const double period = panel_.report_hz > 0 ? 1.0 / panel_.report_hz : 0.0;
    next_report_ += period;
    if (next_report_ <= time + kSameInstant) next_report_ = time + period;  // every step, or after a pause
    Report r{time + panel_.latency_s, x, y, force};
    if (force > 0 && panel_.jitter_px > 0) {
      r.x = std::clamp(x + noise_.uniform(-panel_.jitter_px, panel_.jitter_px), 0.0, double(width_px_));
      r.y = std::clamp(y + noise_.uniform(-panel_.jitter_px, panel_.jitter_px), 0.0, double(height_px_));
    }
    on_report(r);
  }
  release(time);
}

void Touchscreen::on_report(const Report& r) {
  lift_time_ = r.time;
  const bool panel = !panel_.exact();
  if (r.force > 0) {
    if (!touching_ && r.force >= config_.down_force * panel_.down_force_scale) {
      touching_ = true;
      current_ = Touch{};
      current_.time_down = r.time;
      current_.x_down = r.x;
      current_.y_down = r.y;
      current_.started_on_board =
          r.x >= config_.board_x0 && r.x < config_.board_x1 && r.y >= config_.board_y0 && r.y < config_.board_y1;
      if (panel) reports_.clear();
    }
    if (touching_ && r.force >= config_.up_force) {
      current_.time_up = r.time;
      current_.x_up = r.x;
      current_.y_up = r.y;
      current_.peak_force = std::max(current_.peak_force, r.force);
      current_.samples += 1;
      if (panel) reports_.push_back(r);
      return;
    }
  }
  if (touching_) finish_touch();  // no contact, or the force fell below up_force
}

void Touchscreen::finish_touch() {
  touching_ = false;
  Touch t = current_;
  finalize(t);
  if (drops_pending_ > 0 && t.started_on_board && t.gesture != kNoGesture) {
    --drops_pending_;
    ++events_.fault_dropped;
    dropped_.push_back(t);
    return;
  }
  if (panel_.exact()) {
    log(t);
    return;
  }
  // Three draws a touch whatever the probabilities, so the same seed gives the same drops and splits.
  const double u_drop = noise_.uniform(), u_split = noise_.uniform(), u_where = noise_.uniform();
  if (u_drop < panel_.drop_prob) {
    ++events_.dropped;
    dropped_.push_back(t);
    return;
  }
  const std::size_t n = reports_.size();
  if (u_split < panel_.split_prob && n >= 2) {
    // Lifted for a report somewhere in the touch's middle half: two touches, each with its own gesture.
    const std::size_t k =
        std::clamp<std::size_t>(static_cast<std::size_t>(std::lround((0.25 + 0.5 * u_where) * double(n))), 1, n - 1);
    Touch a = touch_of(0, k - 1), b = touch_of(k, n - 1);
    finalize(a);
    finalize(b);
    ++events_.split;
    in_flight_.push_back({reports_[k].time, a});
    in_flight_.push_back({lift_time_, b});
    return;
  }
  in_flight_.push_back({lift_time_, t});
}

Touch Touchscreen::touch_of(std::size_t first, std::size_t last) const {
  Touch t;
  const Report &a = reports_[first], &b = reports_[last];
  t.time_down = a.time, t.x_down = a.x, t.y_down = a.y;
  t.time_up = b.time, t.x_up = b.x, t.y_up = b.y;
  t.started_on_board = a.x >= config_.board_x0 && a.x < config_.board_x1 && a.y >= config_.board_y0 &&
                       a.y < config_.board_y1;
  for (std::size_t i = first; i <= last; ++i) t.peak_force = std::max(t.peak_force, reports_[i].force);
  t.samples = static_cast<int>(last - first + 1);
  return t;
}

void Touchscreen::finalize(Touch& t) const {
  double margin = tip_radius_ / (2 * half_x_) * width_px_ + 1.0;  // a tip radius, in pixels
  t.ended_at_edge = t.x_up <= margin || t.x_up >= width_px_ - margin || t.y_up <= margin ||
                    t.y_up >= height_px_ - margin;
  t.unsafe = t.peak_force > config_.unsafe_force;
  if (t.started_on_board) {
    double s = 1.0 / config_.pixels_per_css_pixel;
    t.gesture = gesture_of((t.x_up - t.x_down) * s, (t.y_up - t.y_down) * s, config_.swipe_threshold_css);
  }
}

void Touchscreen::log(Touch t) {
  t.index = static_cast<int>(touches_.size());
  touches_.push_back(t);
}

void Touchscreen::release(double time) {
  while (!in_flight_.empty() && in_flight_.front().first <= time + kSameInstant) {
    log(in_flight_.front().second);
    in_flight_.pop_front();
  }
}

void Touchscreen::clear() {
  samples_.clear();
  touches_.clear();
  dropped_.clear();
  in_flight_.clear();
  reports_.clear();
  events_ = TouchEvents{};
  clock_started_ = false;
  touching_ = false;
  current_ = Touch{};
}

}  // namespace baxter::sim
