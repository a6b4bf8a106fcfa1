// The brightness the board's edges are found on: luminance's weights with red and blue alike (their
// mean), so that it is the same for BGR and RGB. Each pixel is round(0.2065 (c0 + c2) + 0.587 c1), the
// very byte that cv::transform with the float row (0.2065, 0.587, 0.2065) gives, computed in fixed
// point (15 bits; checked equal for all 2^24 colours, tests/cpp/vision/test_brightness.cpp) at a
// fraction of the float transform's cost.
#pragma once
#include <opencv2/core.hpp>

namespace baxter::vision {

// `out` (made CV_8UC1 of the image's size, reused when it is) from an 8-bit 3-channel image;
// std::invalid_argument for any other type.
void red_blue_brightness(const cv::Mat& image, cv::Mat& out);

}  // namespace baxter::vision
