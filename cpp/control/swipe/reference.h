// The swipe task: where the stylus tip must go for a swipe in one of the four screen directions. From
// the screen's pose, the board rectangle and the direction, five waypoints -- hover above the start,
// touch the start, midway, touch the end, lift off -- and the expected polyline through them, timed
// over the horizon's knots (SwipeTaskSettings: the duration is a setting).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "game/direction.h"
#include "sim/screen_frame.h"

namespace baxter::control {

// Where a swipe goes on the board (pixels as cpp/sim's Touchscreen: x right, y down).
struct BoardRect {
  double x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // negative x1/y1: the whole screen
};

enum class SwipePhase : int {
  kApproach = 0,  // from the start pose to the hover point above the swipe start
  kDescend = 1,   // down to the glass
  kContact = 2,   // on the glass: knots knot_touch_start .. knot_touch_end, dragging along it
  kLift = 3,      // up off the glass
  kHold = 4,      // waiting above the end point
};

struct SwipeTaskSettings {
  // The swipe's timeline, in knots (one knot = the dynamics' substeps x timestep = 12 ms): the iLQR's
  // horizon is the swipe's duration, horizon x knot time, and the waypoints' knots split it. The
  // defaults are as short as the arm allows (0.71 s; the paper took 3 s in 250 steps), each phase
  // measured (benchmarks/RESULTS.md): an approach of 18 knots from the viewing pose keeps the joints
  // within the URDF's velocity limits and the accelerations the effort limits give them (shorter ones
  // reach 1.4 rad/s on the 1.5 rad/s elbow); a contact phase of 18 knots is the shortest that stays
  // one touch through the drag (at 12 a quarter of the swipes break into taps); descent and lift are
  // from a hover 4 mm above the glass. The hold keeps the stylus above the end point until a phone's
  // touch report (up to 80 ms late at 60 Hz) has arrived, so the swipe's own record holds its gesture.
  // timed() sets the knots from phase durations.
  int horizon = 59;             // knots (x 12 ms = 0.71 s)
  int knot_hover = 18;          // 0.22 s: above the start point (the approach, from the start pose)
  int knot_touch_start = 30;    // 0.36 s: on the glass at the start point
  int knot_touch_end = 48;      // 0.58 s: on the glass at the end point (midway halfway between)
  int knot_lift = 52;           // 0.62 s: lifted above the end point, then held
  // The game needs more than 10 CSS px (2 mm) on the dominant axis: 8 mm is 40 CSS px, 4x that, so a
  // touch-down or lift-off a millimetre off its place still swipes.
  double swipe_length = 0.008;  // m; 80 px = 40 CSS px
  // Knots of the contact phase the tip rests on the start point (pressing) before the drag, and on the
  // end point after it: a touch that comes down a little late, or a panel whose touch-down threshold
  // lies higher, still starts where the drag does, so the touch travels the whole swipe_length.
  int dwell_start = 0;
  int dwell_end = 0;
  double max_board_fraction = 0.7;  // the swipe spans at most this fraction of the board's extent
  double hover_height = 0.004;  // m above the glass at the hover and lift-off waypoints
  // The farthest the stylus tip may start from the hover point: the approach has knot_hover knots
  // (0.22 s), and the servos cannot track a much longer path in that time within the joints' limits
  // (from the viewing pose the distance is ~0.17 m). A plan from farther away is refused with a clear error.
  double max_approach_distance = 0.22;  // m
  // The touch waypoints lie this far into the glass. The scene's contact is stiff (solimp 0.95-0.99:
  // ~4 N at 0.1 mm), so the tip itself stays on the surface and the force is set by how far below
  // it the servo targets are: `target_depth` is where the seed joint path puts them (about 1 N with
  // the arm's servo stiffness); the force-band term of the cost refines it.
  double press_depth = 0.0;
  double target_depth = 0.0003;

  // These settings with the timeline of the given phase durations (s, each rounded to whole knots of
  // knot_s, at least one): approach, descent, contact, lift and hold; the horizon is their sum.
  // std::invalid_argument for a duration that is not positive and finite or a knot_s <= 0.
  SwipeTaskSettings timed(double approach_s, double descend_s, double contact_s, double lift_s, double hold_s,
                          double knot_s) const;
  // The swipe's duration in seconds at knots of knot_s.
  double duration_s(double knot_s) const { return horizon * knot_s; }
};

struct Waypoint {
  std::string name;          // "hover above start", "touch start", "midway", "touch end", "lift off"
  Eigen::Vector3d position;  // world
  int knot;
};

struct SwipeReference {
  game::Direction direction = game::kUp;
  sim::ScreenFrame screen;
  std::array<Waypoint, 5> waypoints;
  std::vector<Eigen::Vector3d> tip;  // horizon + 1 reference tip positions, one a knot
  std::vector<SwipePhase> phase;     // horizon + 1
  Eigen::Vector3d start_tip;         // where the tip was when the plan began
  Eigen::Vector2d start_px, end_px;  // the intended touch start and end on the screen, pixels
  double press_depth = 0;

  // The expected polyline: hover, touch start, midway, touch end, lift off.
  std::vector<Eigen::Vector3d> polyline() const;
  // Distance from p to the polyline's contact segment (touch start -> touch end), and to the whole
  // polyline.
  double distance_to_contact_segment(const Eigen::Vector3d& p) const;
  double distance_to_polyline(const Eigen::Vector3d& p) const;
};

// Builds the reference for a swipe from the tip's current position. std::invalid_argument for a bad
// direction/board/settings.
SwipeReference make_swipe_reference(const sim::ScreenFrame& screen, const BoardRect& board, game::Direction direction,
                                    const Eigen::Vector3d& start_tip, const SwipeTaskSettings& settings);

}  // namespace baxter::control
