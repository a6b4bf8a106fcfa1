#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vision/quad.h"

using baxter::vision::is_convex;
using baxter::vision::order_corners;
using baxter::vision::quad_area;
using baxter::vision::Quad;
using baxter::vision::side_ratio;

TEST(Quad, OrdersCornersClockwiseFromTopLeft) {
  const std::array<cv::Point2f, 4> shuffled = {cv::Point2f(10, 90), cv::Point2f(90, 10),
                                               cv::Point2f(12, 8), cv::Point2f(88, 92)};
  const Quad q = order_corners(shuffled);
  EXPECT_EQ(q[0], cv::Point2f(12, 8));
  EXPECT_EQ(q[1], cv::Point2f(90, 10));
  EXPECT_EQ(q[2], cv::Point2f(88, 92));
  EXPECT_EQ(q[3], cv::Point2f(10, 90));
}

TEST(Quad, AreaAndSideRatioOfARectangle) {
  const Quad q = {cv::Point2f(0, 0), cv::Point2f(40, 0), cv::Point2f(40, 20), cv::Point2f(0, 20)};
  EXPECT_DOUBLE_EQ(quad_area(q), 800.0);
  EXPECT_DOUBLE_EQ(side_ratio(q), 0.5);
  EXPECT_TRUE(is_convex(q));
}

TEST(Quad, RejectsNonConvexDegenerateAndNonFinite) {
  const Quad dart = {cv::Point2f(0, 0), cv::Point2f(10, 5), cv::Point2f(20, 0), cv::Point2f(10, 20)};
  EXPECT_FALSE(is_convex(dart));
  const Quad line = {cv::Point2f(0, 0), cv::Point2f(1, 1), cv::Point2f(2, 2), cv::Point2f(3, 3)};
  EXPECT_FALSE(is_convex(line));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Quad bad = {cv::Point2f(nan, 0), cv::Point2f(10, 0), cv::Point2f(10, 10), cv::Point2f(0, 10)};
  EXPECT_FALSE(is_convex(bad));
}
