// The phone's panel on the toy pen scene: reports at its rate and latency, jitter within its bound, the
// touch-down threshold scaled, touches lost and split (seeded and counted), a fault's lost touch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "pen.h"

namespace baxter::sim {
namespace {

// Hover over the centre, press, drag 5 mm (50 px) right over 0.4 s, lift; then wait `after` s.
void drag(Pen& pen, double after = 0.3) {
  pen.go(0, 0, 1, 0.3);
  pen.go(0, 0, -1, 0.3);
  for (int k = 1; k <= 40; ++k) pen.go(5.0 * k / 40, 0, -1, 0.01);
  pen.go(5, 0, 2, after);
}

TEST(TouchPanel, ReportsAtItsRateAndLatency) {
  Pen exact, panel;
  TouchPanel p;
  p.report_hz = 100;  // a report every 5 physics steps
  p.latency_s = 0.05;
  panel.screen->set_panel(p);
  drag(exact);
  // Stop 20 ms after the lift (the exact touch is in by then): the panel's is still in flight.
  panel.go(0, 0, 1, 0.3);
  panel.go(0, 0, -1, 0.3);
  for (int k = 1; k <= 40; ++k) panel.go(5.0 * k / 40, 0, -1, 0.01);
  panel.go(5, 0, 2, 0.02);
  ASSERT_EQ(exact.screen->touches().size(), 1u);
  EXPECT_TRUE(panel.screen->touches().empty());
  panel.go(5, 0, 2, 0.3);
  ASSERT_EQ(panel.screen->touches().size(), 1u);
  const Touch &e = exact.screen->touches()[0], &t = panel.screen->touches()[0];
  EXPECT_EQ(t.gesture, game::kRight);
  // Down and up are report times plus the latency: within one report period after the exact ones.
  EXPECT_GE(t.time_down - 0.05, e.time_down - 1e-9);
  EXPECT_LT(t.time_down - 0.05, e.time_down + 0.01 + 1e-9);
  EXPECT_LE(t.time_up - 0.05, e.time_up + 1e-9);
  EXPECT_GT(t.time_up - 0.05, e.time_up - 0.01);
  // One report every 10 ms of the touch (the exact screen counts every 2 ms step).
  EXPECT_NEAR(t.samples, e.samples / 5.0, 1.5);
  EXPECT_EQ(panel.screen->samples().size(), exact.screen->samples().size());  // the contact log is physical
}

TEST(TouchPanel, JitterStaysWithinItsBound) {
  Pen exact, panel;
  TouchPanel p;
  p.jitter_px = 1.0;
  p.seed = 3;
  panel.screen->set_panel(p);
  drag(exact);
  drag(panel);
  ASSERT_EQ(panel.screen->touches().size(), 1u);
  const Touch &e = exact.screen->touches()[0], &t = panel.screen->touches()[0];
  EXPECT_LE(std::abs(t.x_down - e.x_down), 1.0 + 1e-9);
  EXPECT_LE(std::abs(t.y_up - e.y_up), 1.0 + 1e-9);
  EXPECT_TRUE(t.x_down != e.x_down || t.y_down != e.y_down);  // it did move them
}

TEST(TouchPanel, AScaledThresholdNeedsAHarderPress) {
  // A steady press; the thresholds set just under its force: the model's screen feels it, a panel
  // whose threshold is 1.3 x the model's does not.
  auto press = [](double down_force, double scale) {
    Pen pen;
    if (down_force > 0) {
      TouchscreenConfig c = pen.screen->config();
      c.down_force = down_force, c.up_force = 0.3 * down_force;
      pen.screen->set_config(c);
    }
    TouchPanel p;
    p.down_force_scale = scale;
    pen.screen->set_panel(p);
    pen.go(0, 0, 1, 0.1);
    for (int k = 1; k <= 100; ++k) pen.go(0, 0, 1 - 3.2 * k / 100, 0.004);  // slowly 2.2 mm in
    pen.go(0, 0, -2.2, 0.5);
    double peak = 0;
    for (const TouchSample& s : pen.screen->samples()) peak = std::max(peak, s.force);
    pen.go(0, 0, 2, 0.3);
    return std::make_pair(peak, pen.screen->touches().size());
  };
  const double peak = press(0, 1.0).first;
  ASSERT_GT(peak, 0.2);
  EXPECT_EQ(press(0.9 * peak, 1.0).second, 1u);
  EXPECT_EQ(press(0.9 * peak, 1.3).second, 0u);
}

TEST(TouchPanel, LostAndSplitTouchesAreCountedAndSeeded) {
  Pen lost;
  TouchPanel p;
  p.drop_prob = 1.0;
  lost.screen->set_panel(p);
  drag(lost);
  EXPECT_TRUE(lost.screen->touches().empty());
  ASSERT_EQ(lost.screen->dropped().size(), 1u);
  EXPECT_EQ(lost.screen->dropped()[0].gesture, game::kRight);
  EXPECT_EQ(lost.screen->events().dropped, 1);

  auto split = [](std::uint64_t seed) {
    Pen pen;
    TouchPanel q;
    q.split_prob = 1.0;
    q.report_hz = 120;
    q.seed = seed;
    pen.screen->set_panel(q);
    drag(pen);
    return pen.screen->touches();
  };
  const std::vector<Touch> a = split(5), b = split(5);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].index, 0);
  EXPECT_EQ(a[1].index, 1);
  EXPECT_LT(a[0].time_up, a[1].time_down);
  EXPECT_NEAR(a[0].x_up, a[1].x_down, 3.0);  // the second starts where the first lifted
  EXPECT_EQ(a, b);                           // the same seed, the same split
  Pen pen;
  TouchPanel q;
  q.split_prob = 1.0;
  pen.screen->set_panel(q);
  drag(pen);
  EXPECT_EQ(pen.screen->events().split, 1);
}

TEST(TouchPanel, AFaultLosesTheNextSwipeOnTheBoardOnly) {
  Pen pen;
  TouchscreenConfig c = pen.screen->config();
  c.board_x0 = 50;  // the board: x >= 50 px
  pen.screen->set_config(c);
  pen.screen->drop_next_swipe();
  EXPECT_EQ(pen.screen->drops_pending(), 1);
  pen.go(-7, 0, 1, 0.3);  // a tap off the board (x = 30 px) goes through
  pen.go(-7, 0, -1, 0.2);
  pen.go(-7, 0, 2, 0.2);
  pen.go(0, 0, 1, 0.3);  // a tap on the board (no gesture: the robot feeling the glass) goes through
  pen.go(0, 0, -1, 0.2);
  pen.go(0, 0, 2, 0.2);
  drag(pen);  // lost
  drag(pen);  // registered
  ASSERT_EQ(pen.screen->touches().size(), 3u);
  EXPECT_FALSE(pen.screen->touches()[0].started_on_board);
  EXPECT_TRUE(pen.screen->touches()[1].started_on_board);
  EXPECT_EQ(pen.screen->touches()[1].gesture, kNoGesture);
  EXPECT_EQ(pen.screen->touches()[2].gesture, game::kRight);
  EXPECT_EQ(pen.screen->events().fault_dropped, 1);
  EXPECT_EQ(pen.screen->drops_pending(), 0);
}

TEST(TouchPanel, RejectsBadSettings) {
  Pen pen;
  auto bad = [&](auto change) {
    TouchPanel p;
    change(p);
    EXPECT_THROW(pen.screen->set_panel(p), std::invalid_argument);
  };
  bad([](TouchPanel& p) { p.report_hz = -1; });
  bad([](TouchPanel& p) { p.latency_s = NAN; });
  bad([](TouchPanel& p) { p.down_force_scale = 0; });
  bad([](TouchPanel& p) { p.drop_prob = 1.5; });
  bad([](TouchPanel& p) { p.split_prob = -0.1; });
  EXPECT_THROW(pen.screen->drop_next_swipe(-1), std::invalid_argument);
}

}  // namespace
}  // namespace baxter::sim
