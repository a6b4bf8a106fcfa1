// The phone's touchscreen: MuJoCo contacts between the stylus tip and the screen geom become touch
// samples, touches (down ... up) and, by the original 2048 web game's rule, swipe gestures.
//
// Screen pixels: x to the right, y down, (0, 0) at the top-left corner of the display as a person
// reading the phone sees it; the screen geom's local frame has x = right, y = up, z = out of the glass.
//
// The model's touchscreen reads every physics step's contact exactly. A phone's panel (TouchPanel) is
// worse: it reports at report_hz with latency_s, each report's position off by up to jitter_px, its
// touch-down threshold scaled; now and then it drops a touch or splits one in two. A touch is then
// timed by its reports (time_down/up include the latency) and reaches the log (touches()) only when its
// lift-off report has arrived. Dropped touches never reach the log: dropped() keeps them for the
// referee, and events() counts them, the splits, and the touches a fault dropped.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "game/direction.h"
#include "sim/screen_frame.h"
#include "sim/seeded_noise.h"

namespace baxter::sim {

struct TouchscreenConfig {
  double down_force = 0.10;          // N: a touch starts when the normal force reaches this ...
  double up_force = 0.04;            // N: ... and ends when it falls below this (hysteresis)
  double unsafe_force = 5.0;         // N: a touch whose peak exceeds this is flagged unsafe for the phone
  double pixels_per_css_pixel = 2.0; // device pixel ratio of the display
  double swipe_threshold_css = 10.0; // the original game's threshold (CSS px) on the dominant axis
  // The game board in screen pixels [x0, x1) x [y0, y1): the original listens for touches on its
  // game container only, so a touch must start there. Negative x1/y1 = the whole screen.
  double board_x0 = 0, board_y0 = 0, board_x1 = -1, board_y1 = -1;
};

struct TouchSample {
  double time;   // s, simulation time of the contact
  double x, y;   // screen pixels
  double force;  // N, normal force summed over the tip's contacts with the screen
};

// A touch's gesture: a game::Direction (0..3), or none.
constexpr int kNoGesture = -1;

struct Touch {
  int index = -1;  // its place in the touchscreen's log of completed touches (0, 1, ...)
  double time_down = 0, time_up = 0;
  double x_down = 0, y_down = 0, x_up = 0, y_up = 0;  // screen pixels
  double peak_force = 0;                              // N
  int samples = 0;                                    // physics steps in contact above up_force
  bool started_on_board = false;
  bool ended_at_edge = false;  // lifted within a tip radius of the screen's edge (dragged off it)
  bool unsafe = false;         // peak_force > unsafe_force
  int gesture = kNoGesture;    // a game::Direction, or kNoGesture
};
bool operator==(const Touch& a, const Touch& b);  // every field equal

// How the phone's panel reports (all zeros and a scale of 1: the model's exact touchscreen).
struct TouchPanel {
  double report_hz = 0;         // reports a second; 0: every physics step
  double latency_s = 0;         // a report reaches the phone's software this much later
  double jitter_px = 0;         // each report's x and y off by a uniform amount in +-jitter_px
  double down_force_scale = 1;  // the touch-down threshold is TouchscreenConfig::down_force times this
  double drop_prob = 0;         // probability that a touch is lost
  double split_prob = 0;        // probability that a touch is reported as two (lifted in its middle)
  std::uint64_t seed = 0;       // of the jitter, the drops and the splits
  bool exact() const {
    return report_hz == 0 && latency_s == 0 && jitter_px == 0 && down_force_scale == 1 && drop_prob == 0 &&
           split_prob == 0;
  }
};

// What the panel did to touches: counted from the last clear().
struct TouchEvents {
  int dropped = 0;        // lost by the panel (drop_prob)
  int split = 0;          // reported as two touches (split_prob)
  int fault_dropped = 0;  // lost because a fault asked for it (drop_next_swipe)
};

class Touchscreen {
 public:
  // screen_geom: a box geom (the glass); width_px x height_px: the display's pixel grid over it.
  Touchscreen(const mjModel* m, const std::string& tip_geom, const std::string& screen_geom, int width_px,
              int height_px);

  void set_config(const TouchscreenConfig& config);  // std::invalid_argument for inconsistent values
  const TouchscreenConfig& config() const { return config_; }
  // The panel's reporting (std::invalid_argument for a negative rate, latency or jitter, a scale that
  // is not positive, or a probability outside [0, 1]); forgets any touch in progress.
  void set_panel(const TouchPanel& panel);
  const TouchPanel& panel() const { return panel_; }
  // A fault: the next `n` swipes are lost (touches that start on the board and make a gesture: a swipe
  // the phone never saw; taps and touches too short for a gesture go through).
  void drop_next_swipe(int n = 1);
  int drops_pending() const { return drops_pending_; }
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  int screen_geom() const { return screen_geom_; }
  int tip_geom() const { return tip_geom_; }

  // Reads the contacts of the step just taken (d->contact, forces from mj_contactForce); `time` is the
  // simulation time at which they were detected. Call once after every mj_step.
  void update(const mjModel* m, const mjData* d, double time);

  // The screen's frame (pose, size, pixels <-> world) from d's current kinematics.
  ScreenFrame screen_frame(const mjModel* m, const mjData* d) const;

  const std::vector<TouchSample>& samples() const { return samples_; }  // every step in contact
  const std::vector<Touch>& touches() const { return touches_; }        // completed touches, in order
  const std::vector<Touch>& dropped() const { return dropped_; }        // lost touches (index -1)
  const TouchEvents& events() const { return events_; }
  bool touching() const { return touching_; }
  const Touch& current() const { return current_; }  // the touch in progress (valid if touching())
  void clear();  // forgets the logs, the counts, any touch in progress or in flight (not pending drops)

  // The original game's rule: the dominant axis of the displacement (CSS px, y down) gives the
  // direction (a game::Direction) if its magnitude exceeds the threshold, else kNoGesture.
  static int gesture_of(double dx_css, double dy_css, double threshold_css);

 private:
  struct Report {
    double time, x, y, force;
  };
  // The touch state machine on one report (time already includes the latency).
  void on_report(const Report& r);
  void finish_touch();
  void finalize(Touch& t) const;      // ended_at_edge, unsafe, gesture
  void log(Touch t);                  // into touches_ with its index
  Touch touch_of(std::size_t first, std::size_t last) const;  // from reports_[first..last]
  void release(double time);          // touches whose lift-off report has arrived by `time`

  int tip_geom_ = -1, screen_geom_ = -1;
  int width_px_, height_px_;
  double half_x_ = 0, half_y_ = 0, tip_radius_ = 0;
  TouchscreenConfig config_;
  TouchPanel panel_;
  SeededNoise noise_;
  std::vector<TouchSample> samples_;
  std::vector<Touch> touches_, dropped_;
  std::deque<std::pair<double, Touch>> in_flight_;  // (arrival of the lift-off report, touch)
  std::vector<Report> reports_;                     // of the touch in progress (a panel only)
  TouchEvents events_;
  int drops_pending_ = 0;
  double next_report_ = 0, last_time_ = 0, lift_time_ = 0;
  bool clock_started_ = false;
  bool touching_ = false;
  Touch current_;
};

}  // namespace baxter::sim
