// The phone's touchscreen: MuJoCo contacts between the stylus tip and the screen geom become touch
// samples, touches (down ... up) and, by the original 2048 web game's rule, swipe gestures.
//
// Screen pixels: x to the right, y down, (0, 0) at the top-left corner of the display as a person
// reading the phone sees it; the screen geom's local frame has x = right, y = up, z = out of the glass.
#pragma once

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "game/direction.h"
#include "sim/screen_frame.h"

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

class Touchscreen {
 public:
  // screen_geom: a box geom (the glass); width_px x height_px: the display's pixel grid over it.
  Touchscreen(const mjModel* m, const std::string& tip_geom, const std::string& screen_geom, int width_px,
              int height_px);

  void set_config(const TouchscreenConfig& config);  // std::invalid_argument for inconsistent values
  const TouchscreenConfig& config() const { return config_; }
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
  bool touching() const { return touching_; }
  const Touch& current() const { return current_; }  // the touch in progress (valid if touching())
  void clear();                                       // forgets the log and any touch in progress

  // The original game's rule: the dominant axis of the displacement (CSS px, y down) gives the
  // direction (a game::Direction) if its magnitude exceeds the threshold, else kNoGesture.
  static int gesture_of(double dx_css, double dy_css, double threshold_css);

 private:
  void finish_touch();

  int tip_geom_ = -1, screen_geom_ = -1;
  int width_px_, height_px_;
  double half_x_ = 0, half_y_ = 0, tip_radius_ = 0;
  TouchscreenConfig config_;
  std::vector<TouchSample> samples_;
  std::vector<Touch> touches_;
  bool touching_ = false;
  Touch current_;
};

}  // namespace baxter::sim
