#include "vision/tile_normalizer.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace baxter::vision {

TileNormalizer::TileNormalizer(int tile_size, double sigma, double floor, double clip)
    : tile_size_(tile_size), sigma_(sigma), floor_(floor), clip_(clip) {
  as_float_.create(tile_size, tile_size, CV_32F);
  local_mean_.create(tile_size, tile_size, CV_32F);
  detail_.create(tile_size, tile_size, CV_32F);
}

void TileNormalizer::normalise(const cv::Mat& tile, float* out) {
  CV_Assert(tile.type() == CV_8UC1 && tile.rows == tile_size_ && tile.cols == tile_size_);
  tile.convertTo(as_float_, CV_32F);
  cv::GaussianBlur(as_float_, local_mean_, cv::Size(0, 0), sigma_, sigma_, cv::BORDER_REFLECT);
  cv::subtract(as_float_, local_mean_, detail_);
  double sum_sq = 0.0;
  for (int r = 0; r < tile_size_; ++r) {
    const float* d = detail_.ptr<float>(r);
    for (int c = 0; c < tile_size_; ++c) sum_sq += static_cast<double>(d[c]) * d[c];
  }
  const double rms = std::sqrt(sum_sq / (tile_size_ * tile_size_));
  const float scale = static_cast<float>(1.0 / (std::max(rms, floor_) * clip_));
  for (int r = 0; r < tile_size_; ++r) {
    const float* d = detail_.ptr<float>(r);
    for (int c = 0; c < tile_size_; ++c) *out++ = std::clamp(d[c] * scale, -1.f, 1.f);
  }
}

}  // namespace baxter::vision
