#include "vision/brightness.h"

#include <stdexcept>

#include <opencv2/core/hal/intrin.hpp>

namespace baxter::vision {
namespace {

// 0.2065 and 0.587 in 15-bit fixed point: with these the rounded sum is cv::transform's for every colour.
constexpr int kOuter = 6767, kMiddle = 19234, kShift = 15, kHalf = 1 << (kShift - 1);

inline uchar brightness(const uchar* p) {
  return static_cast<uchar>((kOuter * (p[0] + p[2]) + kMiddle * p[1] + kHalf) >> kShift);
}

}  // namespace

void red_blue_brightness(const cv::Mat& image, cv::Mat& out) {
  if (image.type() != CV_8UC3)
    throw std::invalid_argument("red_blue_brightness: the image must be 8-bit with 3 channels, got type " +
                                std::to_string(image.type()));
  out.create(image.size(), CV_8UC1);
  for (int y = 0; y < image.rows; ++y) {
    const uchar* src = image.ptr<uchar>(y);
    uchar* dst = out.ptr<uchar>(y);
    int x = 0;
#if CV_SIMD128
    const cv::v_int16x8 weights(kOuter, kMiddle, kOuter, kMiddle, kOuter, kMiddle, kOuter, kMiddle);
    const cv::v_int32x4 half = cv::v_setall_s32(kHalf);
    for (; x + 16 <= image.cols; x += 16) {
      cv::v_uint8x16 c0, c1, c2;
      cv::v_load_deinterleave(src + 3 * x, c0, c1, c2);
      cv::v_uint16x8 a0, a1, m0, m1, b0, b1;
      cv::v_expand(c0, a0, a1);
      cv::v_expand(c1, m0, m1);
      cv::v_expand(c2, b0, b1);
      // (outer sum, middle) pairs: one multiply-add of 16-bit pairs gives each pixel's 32-bit sum.
      cv::v_int16x8 p0, p1, p2, p3;
      cv::v_zip(cv::v_reinterpret_as_s16(a0 + b0), cv::v_reinterpret_as_s16(m0), p0, p1);
      cv::v_zip(cv::v_reinterpret_as_s16(a1 + b1), cv::v_reinterpret_as_s16(m1), p2, p3);
      const cv::v_int32x4 r0 = (cv::v_dotprod(p0, weights) + half) >> kShift;
      const cv::v_int32x4 r1 = (cv::v_dotprod(p1, weights) + half) >> kShift;
      const cv::v_int32x4 r2 = (cv::v_dotprod(p2, weights) + half) >> kShift;
      const cv::v_int32x4 r3 = (cv::v_dotprod(p3, weights) + half) >> kShift;
      cv::v_store(dst + x, cv::v_pack_u(cv::v_pack(r0, r1), cv::v_pack(r2, r3)));
    }
#endif
    for (; x < image.cols; ++x) dst[x] = brightness(src + 3 * x);
  }
}

}  // namespace baxter::vision
