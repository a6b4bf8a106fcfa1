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

void Touchscreen::update(const mjModel* m, const mjData* d, double time) {
  double force = 0, wx = 0, wy = 0;
  const ScreenFrame frame = d->ncon > 0 ? screen_frame(m, d) : ScreenFrame{};
  for_each_pair_force(m, d, tip_geom_, screen_geom_, [&](const mjContact& con, double fn) {
    const Eigen::Vector2d px = frame.world_to_pixel(Eigen::Map<const Eigen::Vector3d>(con.pos));
    force += fn;
    wx += fn * px[0];
    wy += fn * px[1];
  });
  if (force > 0) {
    double x = std::clamp(wx / force, 0.0, double(width_px_));
    double y = std::clamp(wy / force, 0.0, double(height_px_));
    samples_.push_back({time, x, y, force});
    if (!touching_ && force >= config_.down_force) {
      touching_ = true;
      current_ = Touch{};
      current_.time_down = time;
      current_.x_down = x;
      current_.y_down = y;
      current_.started_on_board =
          x >= config_.board_x0 && x < config_.board_x1 && y >= config_.board_y0 && y < config_.board_y1;
    }
    if (touching_ && force >= config_.up_force) {
      current_.time_up = time;
      current_.x_up = x;
      current_.y_up = y;
      current_.peak_force = std::max(current_.peak_force, force);
      current_.samples += 1;
      return;
    }
  }
  if (touching_) finish_touch();  // no contact, or the force fell below up_force
}

void Touchscreen::finish_touch() {
  touching_ = false;
  Touch& t = current_;
  double margin = tip_radius_ / (2 * half_x_) * width_px_ + 1.0;  // a tip radius, in pixels
  t.ended_at_edge = t.x_up <= margin || t.x_up >= width_px_ - margin || t.y_up <= margin ||
                    t.y_up >= height_px_ - margin;
  t.unsafe = t.peak_force > config_.unsafe_force;
  if (t.started_on_board) {
    double s = 1.0 / config_.pixels_per_css_pixel;
    t.gesture = gesture_of((t.x_up - t.x_down) * s, (t.y_up - t.y_down) * s, config_.swipe_threshold_css);
  }
  t.index = static_cast<int>(touches_.size());
  touches_.push_back(t);
}

void Touchscreen::clear() {
  samples_.clear();
  touches_.clear();
  touching_ = false;
  current_ = Touch{};
}

}  // namespace baxter::sim
