// The swipe task on the project's scene (urdf/scene.xml): waypoint geometry, reachability errors,
// and one full plan + execution whose gesture the touchscreen must register.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "control/swipe/execution.h"
#include "control/swipe/planner.h"
#include "sim/world.h"

namespace baxter::control {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";
sim::ScreenFrame test_screen() {
  sim::ScreenFrame s;
  s.center = Eigen::Vector3d(0.7, -0.4, -0.19);
  s.right = Eigen::Vector3d(0, -1, 0);
  s.up = Eigen::Vector3d(1, 0, 0);
  s.normal = Eigen::Vector3d(0, 0, 1);
  s.half_width = 0.032;
  s.half_height = 0.069;
  s.width_px = 640;
  s.height_px = 1380;
  return s;
}

TEST(SwipeTask, WaypointsFollowTheDirectionOnTheBoard) {
  const sim::ScreenFrame screen = test_screen();
  const BoardRect board{40, 400, 600, 960};
  SwipeTaskSettings s;
  const Eigen::Vector2d dir_px[4] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};
  for (int d = 0; d < 4; ++d) {
    const SwipeReference r =
        make_swipe_reference(screen, board, static_cast<game::Direction>(d), screen.center + 0.2 * screen.normal, s);
    const Eigen::Vector2d delta = r.end_px - r.start_px;
    EXPECT_NEAR(delta.dot(dir_px[d]), 1e4 * s.swipe_length, 1e-9) << "swipe_length at 10 px/mm along the direction";
    EXPECT_GT(delta.dot(dir_px[d]) / 2.0, 2 * 10.0) << "well over the game's 10 CSS px (2 px each)";
    EXPECT_NEAR((delta - delta.dot(dir_px[d]) * dir_px[d]).norm(), 0.0, 1e-9);
    EXPECT_NEAR(0.5 * (r.start_px + r.end_px).x(), 320.0, 1e-9) << "centred on the board";
    EXPECT_NEAR(0.5 * (r.start_px + r.end_px).y(), 680.0, 1e-9);
    ASSERT_EQ(r.tip.size(), static_cast<size_t>(s.horizon + 1));
    EXPECT_EQ(r.waypoints[0].name, "hover above start");
    EXPECT_EQ(r.waypoints[4].name, "lift off");
    EXPECT_NEAR((r.waypoints[0].position - r.waypoints[1].position).dot(screen.normal), s.hover_height, 1e-12);
    EXPECT_NEAR((r.waypoints[2].position - 0.5 * (r.waypoints[1].position + r.waypoints[3].position)).norm(), 0, 1e-12);
    for (int t = 0; t <= s.horizon; ++t) {
      const double h = (r.tip[t] - screen.center).dot(screen.normal);
      if (r.phase[t] == SwipePhase::kContact) {
        EXPECT_NEAR(h, -s.press_depth, 1e-12) << "t=" << t;
      } else {
        EXPECT_GT(h, -1e-12) << "t=" << t;
      }
    }
    EXPECT_EQ((r.tip[s.horizon] - r.waypoints[4].position).norm(), 0.0);
    EXPECT_LT(r.distance_to_contact_segment(r.waypoints[2].position), 1e-12);
  }
  SwipeTaskSettings bad;
  bad.knot_touch_end = bad.horizon + 40;
  EXPECT_THROW(make_swipe_reference(screen, board, game::kUp, screen.center, bad), std::invalid_argument);
}

TEST(SwipeTask, DwellsRestTheTipOnTheEndsOfTheDrag) {
  const sim::ScreenFrame screen = test_screen();
  const BoardRect board{40, 400, 600, 960};
  SwipeTaskSettings s;
  s.dwell_start = 5;
  s.dwell_end = 4;
  const SwipeReference r = make_swipe_reference(screen, board, game::kLeft, screen.center + 0.2 * screen.normal, s);
  const Eigen::Vector3d a = r.waypoints[1].position, b = r.waypoints[3].position;
  for (int t = s.knot_touch_start; t <= s.knot_touch_start + s.dwell_start; ++t) {
    EXPECT_EQ((r.tip[t] - a).norm(), 0.0) << "resting on the start point at t=" << t;
  }
  for (int t = s.knot_touch_end - s.dwell_end; t <= s.knot_touch_end; ++t) {
    EXPECT_LT((r.tip[t] - b).norm(), 1e-12) << "resting on the end point at t=" << t;
  }
  const int mid = s.knot_touch_start + s.dwell_start + 1;
  EXPECT_GT((r.tip[mid] - a).norm(), 0.0) << "dragging right after the dwell";
  EXPECT_EQ(r.waypoints[2].knot, (s.knot_touch_start + s.dwell_start + s.knot_touch_end - s.dwell_end) / 2)
      << "the midway point halfway through the drag";
  SwipeTaskSettings none = s;
  none.dwell_start = none.dwell_end = 0;
  const SwipeReference r0 = make_swipe_reference(screen, board, game::kLeft, screen.center + 0.2 * screen.normal, none);
  EXPECT_GT((r0.tip[s.knot_touch_start + 2] - a).norm(), 0.0) << "without dwells the drag starts at once";
  SwipeTaskSettings bad = s;
  bad.dwell_end = s.knot_touch_end - s.knot_touch_start - s.dwell_start;
  EXPECT_THROW(make_swipe_reference(screen, board, game::kUp, screen.center, bad), std::invalid_argument);
  bad.dwell_end = -1;
  EXPECT_THROW(make_swipe_reference(screen, board, game::kUp, screen.center, bad), std::invalid_argument);
}

TEST(SwipeTask, TimedSetsTheKnotsAndTheHorizonFromPhaseDurations) {
  const SwipeTaskSettings s = SwipeTaskSettings{}.timed(0.3, 0.1, 0.2, 0.05, 0.1, 0.012);
  EXPECT_EQ(s.knot_hover, 25);
  EXPECT_EQ(s.knot_touch_start, 25 + 8);
  EXPECT_EQ(s.knot_touch_end, 33 + 17);
  EXPECT_EQ(s.knot_lift, 50 + 4);
  EXPECT_EQ(s.horizon, 54 + 8) << "the horizon follows the duration";
  EXPECT_NEAR(s.duration_s(0.012), 62 * 0.012, 1e-12);
  EXPECT_EQ(s.swipe_length, SwipeTaskSettings{}.swipe_length) << "the rest is kept";
  EXPECT_THROW(SwipeTaskSettings{}.timed(0.3, 0, 0.2, 0.05, 0.1, 0.012), std::invalid_argument);
  EXPECT_THROW(SwipeTaskSettings{}.timed(0.3, 0.1, 0.2, 0.05, 0.1, 0), std::invalid_argument);
  const SwipeTaskSettings d;
  EXPECT_LE(d.duration_s(0.012), 0.75) << "the default swipe is well under a second";
}

class SwipeOnScene : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::ifstream(kScene).good()) GTEST_SKIP() << "no " << kScene;
    world = std::make_unique<sim::World>(kScene);
    world->set_qpos(sim::viewing_qpos());
    sim::TouchscreenConfig c = world->touchscreen().config();
    c.board_x0 = 40, c.board_y0 = 400, c.board_x1 = 600, c.board_y1 = 960;  // display.LAYOUT's board
    world->touchscreen().set_config(c);
  }
  std::unique_ptr<sim::World> world;
};

TEST_F(SwipeOnScene, PlansOnTheScreenFrameItIsGiven) {
  // An estimate 3 mm to the screen's right of the truth: the whole reference moves with it.
  SwipePlannerSettings s;
  s.ilqr.max_iterations = 0;
  s.validate = false;
  SwipePlanner planner(world->model(), s);
  const sim::ScreenFrame truth = world->screen_frame();
  sim::ScreenFrame estimate = truth;
  estimate.center += 0.003 * truth.right;
  const BoardRect board{40, 400, 600, 960};
  const SwipePlan on_truth = planner.plan(world->data(), game::kUp, board, truth);
  const SwipePlan on_estimate = planner.plan(world->data(), game::kUp, board, estimate);
  EXPECT_EQ(on_estimate.reference.screen.center, estimate.center);
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d shift = on_estimate.reference.waypoints[i].position - on_truth.reference.waypoints[i].position;
    EXPECT_LT((shift - 0.003 * truth.right).norm(), 1e-12) << on_truth.reference.waypoints[i].name;
  }
  EXPECT_EQ(on_estimate.reference.start_px, on_truth.reference.start_px) << "the same pixels, elsewhere";
}

TEST_F(SwipeOnScene, PhoneOutOfReachNamesTheWaypoint) {
  const int phone = mj_name2id(world->model(), mjOBJ_BODY, "phone");
  ASSERT_GE(phone, 0);
  world->model()->body_pos[3 * phone + 0] += 1.5;  // 1.5 m further away than the table
  mj_forward(world->model(), world->data());
  SwipePlanner planner(world->model());
  try {
    planner.plan(world->data(), game::kUp, BoardRect{40, 400, 600, 960}, world->screen_frame());
    FAIL() << "expected UnreachableWaypoint";
  } catch (const UnreachableWaypoint& e) {
    EXPECT_EQ(e.waypoint(), "hover above start");
    EXPECT_NE(std::string(e.what()).find("'hover above start'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("out of the arm's reach"), std::string::npos) << e.what();
  }
}

TEST_F(SwipeOnScene, ArmFarFromThePhoneIsToldToMoveCloserNotCalledOutOfReach) {
  // All joints at 0: a straight arm, 0.84 m from the swipe's start. The phone is in reach (the IK
  // gets there from another seed), so the error is the distance, not reachability.
  world->set_qpos(Eigen::VectorXd::Zero(7));
  SwipePlanner planner(world->model());
  try {
    planner.plan(world->data(), game::kLeft, BoardRect{40, 400, 600, 960}, world->screen_frame());
    FAIL() << "expected std::invalid_argument";
  } catch (const UnreachableWaypoint& e) {
    FAIL() << "called unreachable: " << e.what();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_approach_distance"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("VIEWING_Q"), std::string::npos) << e.what();
  }
}

TEST_F(SwipeOnScene, PlannedSwipeRegistersItsDirection) {
  SwipePlannerSettings s;
  s.ilqr.max_iterations = 6;  // enough to test the machinery in seconds; the CLI runs 15
  s.touchscreen = world->touchscreen().config();
  SwipePlanner planner(world->model(), s);
  const SwipePlan plan = planner.plan(world->data(), game::kLeft, BoardRect{40, 400, 600, 960}, world->screen_frame());
  ASSERT_EQ(plan.ilqr.u.size(), static_cast<size_t>(s.task.horizon));
  ASSERT_EQ(plan.ilqr.K.size(), static_cast<size_t>(s.task.horizon));
  for (size_t i = 1; i < plan.ilqr.cost.size(); ++i) EXPECT_LE(plan.ilqr.cost[i], plan.ilqr.cost[i - 1]);
  EXPECT_LT(plan.ilqr.cost.back(), 0.5 * plan.ilqr.cost.front());
  for (const auto& x : plan.ilqr.x) ASSERT_TRUE(x.allFinite());
  EXPECT_TRUE(plan.touch_check.intended(static_cast<int>(game::kLeft), 5.0));
  const SwipeExecution e = execute_swipe(*world, plan);
  EXPECT_EQ(e.error, "");
  EXPECT_TRUE(e.registered_intended) << "gesture " << e.gesture << ", touches " << e.touches.size();
  EXPECT_EQ(e.gesture, static_cast<int>(game::kLeft));
  EXPECT_GT(e.peak_force, 0.1);
  EXPECT_LT(e.peak_force, 5.0);
  EXPECT_EQ(e.other_contact_steps, 0);
  EXPECT_LT(e.tracking_rms_m, 0.5e-3);
  EXPECT_LT(e.tracking_max_m, 2e-3);

  // A warm re-solve from the state at knot 0 (the same) starts from the optimum: few iterations.
  world->set_qpos(sim::viewing_qpos());
  const SwipePlan again = planner.replan(world->data(), plan, 0);
  EXPECT_LE(again.ilqr.cost.front(), plan.ilqr.cost.front());
}

}  // namespace
// The touch check measures the plan's contact tracking as execution does, and a valid plan that
// tracks worse than retry_tracking_rms is re-planned pressing harder, the better-tracking one kept.
TEST_F(SwipeOnScene, PoorlyTrackingPlanIsReplannedAndTheBetterTrackingKept) {
  SwipePlannerSettings s;
  s.ilqr.max_iterations = 6;
  s.touchscreen = world->touchscreen().config();
  s.retry_tracking_rms = 1e9;  // never retry on tracking
  const BoardRect board{40, 400, 600, 960};
  const SwipePlan once = SwipePlanner(world->model(), s).plan(world->data(), game::kUp, board, world->screen_frame());
  ASSERT_TRUE(once.touch_check.intended(static_cast<int>(game::kUp), 5.0));
  EXPECT_GT(once.touch_check.tracking_rms, 0);
  const SwipeExecution e = execute_swipe(*world, once);
  EXPECT_NEAR(once.touch_check.tracking_rms, e.tracking_rms_m, 0.05e-3) << "the planning simulation predicts execution";
  world->set_qpos(sim::viewing_qpos());
  s.retry_tracking_rms = 0;  // always try the harder re-plan
  const SwipePlan best = SwipePlanner(world->model(), s).plan(world->data(), game::kUp, board, world->screen_frame());
  ASSERT_TRUE(best.touch_check.intended(static_cast<int>(game::kUp), 5.0));
  EXPECT_LE(best.touch_check.tracking_rms, once.touch_check.tracking_rms);
  EXPECT_GE(best.solve_s, once.solve_s) << "two plans were made";
}

}  // namespace baxter::control
