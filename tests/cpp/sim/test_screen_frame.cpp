// The screen's frame: pixels <-> world both ways, on the glass box's outer face as the touchscreen sees
// it, and a frame's maps being those of its own numbers (so an estimate works as well as the truth).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/screen_frame.h"
#include "sim/world.h"

namespace baxter::sim {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

TEST(ScreenFrame, CornersAreTheGlassBoxsOuterFaceAndPixelsRoundTrip) {
  World w(kScene);
  const ScreenFrame s = w.screen_frame();
  EXPECT_EQ(s.width_px, 640);
  EXPECT_EQ(s.height_px, 1380);
  const int g = w.touchscreen().screen_geom();
  const double* size = w.model()->geom_size + 3 * g;
  const Eigen::Matrix4d T = w.geom_pose("screen");
  // Pixel (0, 0) is the top-left corner: local (-hx, +hy, +hz); (W, H) the bottom-right one.
  const Eigen::Vector3d top_left = (T * Eigen::Vector4d(-size[0], size[1], size[2], 1)).head<3>();
  const Eigen::Vector3d bottom_right = (T * Eigen::Vector4d(size[0], -size[1], size[2], 1)).head<3>();
  EXPECT_LT((s.pixel_to_world(0, 0) - top_left).norm(), 1e-12);
  EXPECT_LT((s.pixel_to_world(640, 1380) - bottom_right).norm(), 1e-12);
  EXPECT_LT((s.normal - T.block<3, 1>(0, 2)).norm(), 1e-12);
  for (double x : {0.0, 17.5, 320.0, 639.0}) {
    for (double y : {0.0, 400.25, 1379.0}) {
      const Eigen::Vector3d p = s.pixel_to_world(x, y, 0.004);
      EXPECT_NEAR((p - s.center).dot(s.normal), 0.004, 1e-12);
      EXPECT_LT((s.world_to_pixel(p) - Eigen::Vector2d(x, y)).norm(), 1e-9) << x << ", " << y;
    }
  }
}

TEST(ScreenFrame, AFrameMapsByItsOwnNumbers) {
  ScreenFrame s;  // a frame made by hand (an estimate): 64 x 138 mm, 10 px a mm, turned 90 degrees
  s.center = Eigen::Vector3d(0.7, -0.4, -0.19);
  s.right = Eigen::Vector3d(0, -1, 0);
  s.up = Eigen::Vector3d(1, 0, 0);
  s.normal = Eigen::Vector3d(0, 0, 1);
  s.half_width = 0.032, s.half_height = 0.069;
  s.width_px = 640, s.height_px = 1380;
  EXPECT_LT((s.pixel_to_world(320, 690) - s.center).norm(), 1e-15);
  EXPECT_LT((s.pixel_to_world(330, 690) - (s.center + 0.001 * s.right)).norm(), 1e-15) << "10 px a mm";
  EXPECT_LT((s.pixel_to_world(320, 680) - (s.center + 0.001 * s.up)).norm(), 1e-15) << "y runs down";
  EXPECT_LT((s.world_to_pixel(s.center + 0.05 * s.normal) - Eigen::Vector2d(320, 690)).norm(), 1e-12)
      << "projected along the normal";
}

TEST(ScreenFrame, OnlyABoxWithAPixelGridIsAScreen) {
  World w(kScene);
  const int box = w.touchscreen().screen_geom();
  const int tip = w.touchscreen().tip_geom();  // a sphere
  EXPECT_THROW(screen_frame_of_geom(w.model(), w.data(), tip, 640, 1380), std::invalid_argument);
  EXPECT_THROW(screen_frame_of_geom(w.model(), w.data(), box, 0, 1380), std::invalid_argument);
  EXPECT_THROW(screen_frame_of_geom(w.model(), w.data(), -1, 640, 1380), std::invalid_argument);
}

}  // namespace
}  // namespace baxter::sim
