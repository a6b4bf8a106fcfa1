// The screen texture's partial upload: which rectangles a new picture changed, and that uploading only
// those renders what mjr_uploadTexture of the whole texture renders.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "sim/gl_screen_texture.h"
#include "sim/world.h"

namespace baxter::sim {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";
constexpr int kW = 640, kH = 1380;

std::vector<std::uint8_t> picture(std::uint8_t fill) { return std::vector<std::uint8_t>(kW * kH * 3, fill); }
void set_texel(std::vector<std::uint8_t>& p, int x, int y, std::uint8_t v) { p[(std::size_t(y) * kW + x) * 3 + 1] = v; }

TEST(ScreenTexture, ChangedRectsAreTheRunsOfChangedRows) {
  auto a = picture(10), b = a;
  EXPECT_TRUE(changed_rects(a.data(), b.data(), kW, kH).empty());
  set_texel(b, 7, 3, 99);
  auto one = changed_rects(a.data(), b.data(), kW, kH);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].x0, 7);
  EXPECT_EQ(one[0].x1, 8);
  EXPECT_EQ(one[0].y0, 3);
  EXPECT_EQ(one[0].y1, 4);
  set_texel(b, 600, 10, 1);  // 7 rows on: the same rectangle, wider
  set_texel(b, 300, 500, 1);  // far below: a rectangle of its own
  auto two = changed_rects(a.data(), b.data(), kW, kH);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].x0, 7);
  EXPECT_EQ(two[0].x1, 601);
  EXPECT_EQ(two[0].y1, 11);
  EXPECT_EQ(two[1].y0, 500);
  EXPECT_EQ(two[1].x0, 300);
}

TEST(ScreenTexture, ManyPendingRectsBecomeTheirBoundingBox) {
  std::vector<TexelRect> pending;
  for (int i = 0; i < 40; ++i) add_changes(pending, {{i, 30 * i, i + 1, 30 * i + 1}});
  ASSERT_LE(pending.size(), 17u);
  int x1 = 0, y1 = 0;
  for (const TexelRect& r : pending) x1 = std::max(x1, r.x1), y1 = std::max(y1, r.y1);
  EXPECT_EQ(x1, 40);
  EXPECT_EQ(y1, 30 * 39 + 1);
}

TEST(ScreenTexture, APartialUploadRendersWhatAFullUploadRenders) {
  setenv("BAXTER2048_SCREEN_UPLOAD", "full", 1);
  World full(kScene);
  full.render("right_hand_camera", 64, 40);
  unsetenv("BAXTER2048_SCREEN_UPLOAD");
  World partial(kScene);
  partial.render("right_hand_camera", 64, 40);
  EXPECT_EQ(full.screen_upload(), "full");
  if (partial.render_backend() == "osmesa") {
    ASSERT_EQ(partial.screen_upload(), "partial");  // llvmpipe: its mipmaps are the CPU's halving
  }
  std::mt19937 rng(3);
  auto p = picture(200);
  for (int round = 0; round < 6; ++round) {
    // A block of noise somewhere, and a single texel elsewhere.
    int x0 = rng() % 600, y0 = rng() % 1300;
    for (int y = y0; y < y0 + 1 + int(rng() % 80); ++y) {
      for (int x = x0; x < x0 + 1 + int(rng() % 40); ++x) set_texel(p, x, y, std::uint8_t(rng()));
    }
    set_texel(p, rng() % kW, rng() % kH, std::uint8_t(rng()));
    full.set_screen_texture(p.data(), kW, kH);
    partial.set_screen_texture(p.data(), kW, kH);
    for (const char* cam : {"right_hand_camera", "phone_top", "overview"}) {
      EXPECT_EQ(full.render(cam, 320, 200), partial.render(cam, 320, 200)) << cam << " round " << round;
    }
  }
}

}  // namespace
}  // namespace baxter::sim
