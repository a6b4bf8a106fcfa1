// Normalises one grey tile for the classifier with an adaptive Gaussian filter: the local mean
// (Gaussian-weighted, sigma in tile pixels) is subtracted, which removes lighting gradients and
// glare ramps, and the result is divided by the tile's remaining RMS contrast (with a floor, so an
// empty cell's sensor noise is not blown up into texture). Text polarity is kept: dark digits on
// light tiles (2, 4) stay negative, light digits on coloured tiles positive. Output in [-1, 1].
#pragma once
#include <opencv2/core.hpp>

namespace baxter::vision {

class TileNormalizer {
 public:
  TileNormalizer(int tile_size, double sigma, double floor, double clip);

  // tile: tile_size x tile_size CV_8UC1. out: tile_size * tile_size floats, row-major.
  void normalise(const cv::Mat& tile, float* out);

 private:
  int tile_size_;
  double sigma_, floor_, clip_;
  cv::Mat as_float_, local_mean_, detail_;  // reused
};

}  // namespace baxter::vision
