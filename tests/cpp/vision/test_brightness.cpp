#include <gtest/gtest.h>

#include <stdexcept>

#include <opencv2/core.hpp>

#include "vision/brightness.h"

using baxter::vision::red_blue_brightness;

namespace {

cv::Mat float_transform(const cv::Mat& image) {
  cv::Mat out;
  cv::transform(image, out, cv::Matx13f(0.2065f, 0.587f, 0.2065f));
  return out;
}

}  // namespace

TEST(RedBlueBrightness, IsTheFloatTransformsByteForEveryColour) {
  cv::Mat all(4096, 4096, CV_8UC3);
  for (int i = 0; i < 1 << 24; ++i) {
    uchar* p = all.ptr<uchar>() + 3 * static_cast<size_t>(i);
    p[0] = static_cast<uchar>(i), p[1] = static_cast<uchar>(i >> 8), p[2] = static_cast<uchar>(i >> 16);
  }
  cv::Mat fast;
  red_blue_brightness(all, fast);
  const cv::Mat reference = float_transform(all);
  ASSERT_EQ(fast.type(), CV_8UC1);
  ASSERT_EQ(fast.size(), all.size());
  EXPECT_EQ(cv::countNonZero(fast != reference), 0);
}

TEST(RedBlueBrightness, RowsOfAnyWidthAndViewsIntoLargerImages) {
  cv::RNG rng(7);
  cv::Mat big(37, 101, CV_8UC3);
  rng.fill(big, cv::RNG::UNIFORM, 0, 256);
  cv::Mat out;
  for (int width : {1, 15, 16, 17, 33, 100}) {
    const cv::Mat view = big(cv::Rect(1, 2, width, 30));  // not continuous: rows have gaps between them
    red_blue_brightness(view, out);
    EXPECT_EQ(cv::countNonZero(out != float_transform(view)), 0) << "width " << width;
  }
}

TEST(RedBlueBrightness, RedAndBlueWeighAlike) {
  cv::Mat bgr(1, 2, CV_8UC3), out;
  bgr.at<cv::Vec3b>(0, 0) = {200, 10, 0};
  bgr.at<cv::Vec3b>(0, 1) = {0, 10, 200};
  red_blue_brightness(bgr, out);
  EXPECT_EQ(out.at<uchar>(0, 0), out.at<uchar>(0, 1));
}

TEST(RedBlueBrightness, RejectsWhatIsNotEightBitColour) {
  cv::Mat out;
  EXPECT_THROW(red_blue_brightness(cv::Mat(4, 4, CV_8UC1), out), std::invalid_argument);
  EXPECT_THROW(red_blue_brightness(cv::Mat(4, 4, CV_32FC3), out), std::invalid_argument);
}
