// The touchscreen's gesture rule and its touch state machine, fed by real contacts of a small inline
// scene (a ball on a slider pressed onto a glass box by a position servo), and its config checks.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "pen.h"
#include "sim/mujoco_errors.h"
#include "sim/touchscreen.h"

namespace baxter::sim {
namespace {

TEST(GestureRule, DominantAxisBeyondTenCssPixels) {
  EXPECT_EQ(Touchscreen::gesture_of(0, -11, 10), game::kUp);
  EXPECT_EQ(Touchscreen::gesture_of(11, 0, 10), game::kRight);
  EXPECT_EQ(Touchscreen::gesture_of(0, 11, 10), game::kDown);
  EXPECT_EQ(Touchscreen::gesture_of(-11, 0, 10), game::kLeft);
  EXPECT_EQ(Touchscreen::gesture_of(10, 0, 10), kNoGesture);  // must exceed, as the original's ">"
  EXPECT_EQ(Touchscreen::gesture_of(-7, 7, 10), kNoGesture);
  EXPECT_EQ(Touchscreen::gesture_of(30, 30, 10), game::kDown);  // a tie is vertical: absDx > absDy is false
  EXPECT_EQ(Touchscreen::gesture_of(31, -30, 10), game::kRight);
}

TEST(Touchscreen, PressAndDragGivesOneGestureInScreenPixels) {
  Pen pen;
  pen.go(0, 0, 1, 0.3);  // hover 1 mm above: no contact
  EXPECT_TRUE(pen.screen->samples().empty());
  pen.go(0, 0, -1, 0.3);  // press
  ASSERT_TRUE(pen.screen->touching());
  for (int k = 1; k <= 40; ++k) pen.go(5.0 * k / 40, 0, -1, 0.01);  // drag 5 mm = 50 px to the right
  pen.go(5, 0, 2, 0.3);  // lift
  ASSERT_EQ(pen.screen->touches().size(), 1u);
  const Touch& t = pen.screen->touches()[0];
  EXPECT_EQ(t.gesture, game::kRight);
  EXPECT_NEAR(t.x_down, 100, 2);  // the centre of a 200 x 100 px screen
  EXPECT_NEAR(t.y_down, 50, 2);
  EXPECT_NEAR(t.x_up - t.x_down, 50, 5);
  EXPECT_GT(t.peak_force, 0.5);
  EXPECT_FALSE(t.unsafe);
  EXPECT_FALSE(pen.screen->touching());
}

TEST(Touchscreen, ScreenUpIsPixelYDown) {
  Pen pen;
  pen.go(0, 0, -1, 0.3);
  for (int k = 1; k <= 40; ++k) pen.go(0, 3.0 * k / 40, -1, 0.01);  // +y of the glass = up on the screen
  pen.go(0, 3, 2, 0.3);
  ASSERT_EQ(pen.screen->touches().size(), 1u);
  EXPECT_EQ(pen.screen->touches()[0].gesture, game::kUp);
  EXPECT_LT(pen.screen->touches()[0].y_up, pen.screen->touches()[0].y_down);
}

TEST(Touchscreen, TouchMustStartOnTheBoard) {
  Pen pen;
  TouchscreenConfig c = pen.screen->config();
  c.board_x0 = 150;  // the board is the right quarter only
  pen.screen->set_config(c);
  pen.go(0, 0, -1, 0.3);
  for (int k = 1; k <= 40; ++k) pen.go(5.0 * k / 40, 0, -1, 0.01);
  pen.go(5, 0, 2, 0.3);
  ASSERT_EQ(pen.screen->touches().size(), 1u);
  EXPECT_FALSE(pen.screen->touches()[0].started_on_board);
  EXPECT_EQ(pen.screen->touches()[0].gesture, kNoGesture);
}

TEST(Touchscreen, HardPressIsUnsafeAndClearForgets) {
  Pen pen;
  for (int k = 1; k <= 50; ++k) pen.go(0, 0, -30.0 * k / 50, 0.01);  // the servo pushes 30 mm in
  pen.go(0, 0, 2, 0.3);
  ASSERT_GE(pen.screen->touches().size(), 1u);  // the light toy pen may bounce as it lifts
  const auto& all = pen.screen->touches();
  const Touch& hard = *std::max_element(all.begin(), all.end(), [](const Touch& a, const Touch& b) {
    return a.peak_force < b.peak_force;
  });
  EXPECT_GT(hard.peak_force, 5.0);
  EXPECT_TRUE(hard.unsafe);
  for (std::size_t i = 0; i < pen.screen->touches().size(); ++i) {
    EXPECT_EQ(pen.screen->touches()[i].unsafe, pen.screen->touches()[i].peak_force > 5.0);
  }
  pen.screen->clear();
  EXPECT_TRUE(pen.screen->touches().empty());
  EXPECT_TRUE(pen.screen->samples().empty());
}

TEST(Touchscreen, RejectsBadConfigAndGeoms) {
  Pen pen;
  TouchscreenConfig c;
  c.up_force = 1.0, c.down_force = 0.5;
  EXPECT_THROW(pen.screen->set_config(c), std::invalid_argument);
  c = TouchscreenConfig{};
  c.board_x0 = 300;
  EXPECT_THROW(pen.screen->set_config(c), std::invalid_argument);
  EXPECT_THROW(Touchscreen(pen.m, "nib", "screen", 200, 100), std::invalid_argument);
  EXPECT_THROW(Touchscreen(pen.m, "tip", "tip", 200, 100), std::invalid_argument);  // not a box
}

}  // namespace
}  // namespace baxter::sim
