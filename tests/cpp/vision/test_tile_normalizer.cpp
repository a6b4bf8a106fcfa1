#include <gtest/gtest.h>

#include <vector>

#include <opencv2/imgproc.hpp>

#include "vision/tile_normalizer.h"

using baxter::vision::TileNormalizer;

TEST(TileNormalizer, FlatTileBecomesZeroWhateverItsBrightness) {
  TileNormalizer n(32, 6.0, 6.0, 4.0);
  std::vector<float> out(32 * 32);
  for (int level : {0, 90, 255}) {
    n.normalise(cv::Mat(32, 32, CV_8U, cv::Scalar(level)), out.data());
    for (float v : out) ASSERT_NEAR(v, 0.f, 1e-5f) << "level " << level;
  }
}

TEST(TileNormalizer, KeepsPolarityAndIsInvariantToBrightnessAndGain) {
  TileNormalizer n(32, 6.0, 6.0, 4.0);
  cv::Mat dark_digit(32, 32, CV_8U, cv::Scalar(220));
  cv::rectangle(dark_digit, cv::Rect(12, 6, 8, 20), cv::Scalar(100), cv::FILLED);
  std::vector<float> a(32 * 32), b(32 * 32);
  n.normalise(dark_digit, a.data());
  EXPECT_LT(a[16 * 32 + 16], -0.2f);  // the dark stroke stays negative
  EXPECT_GT(a[2 * 32 + 2], 0.0f);
  // Same picture at half gain and an offset: same output (contrast is well above the floor).
  cv::Mat dimmer;
  dark_digit.convertTo(dimmer, CV_8U, 0.5, 10.0);
  n.normalise(dimmer, b.data());
  for (int i = 0; i < 32 * 32; ++i) ASSERT_NEAR(a[i], b[i], 0.03f) << "pixel " << i;
  for (float v : a) {
    ASSERT_GE(v, -1.f);
    ASSERT_LE(v, 1.f);
  }
}

TEST(TileNormalizer, NoiseOnAFlatTileStaysSmall) {
  TileNormalizer n(32, 6.0, 6.0, 4.0);
  cv::Mat tile(32, 32, CV_8U);
  cv::RNG rng(3);
  rng.fill(tile, cv::RNG::NORMAL, 180, 2.0);
  std::vector<float> out(32 * 32);
  n.normalise(tile, out.data());
  double sq = 0.0;
  for (float v : out) sq += v * v;
  EXPECT_LT(std::sqrt(sq / out.size()), 0.15);
}
