#include "vision/image_ops.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace baxter::vision {
namespace {

void check_image(const cv::Mat& image, const char* what) {
  if (image.empty()) throw std::invalid_argument(std::string(what) + ": the image is empty");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw std::invalid_argument(std::string(what) + ": the image must be 8-bit with 1 or 3 channels");
}

void check_size(int width, int height, const char* what) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw std::invalid_argument(std::string(what) + ": width and height must be in 1..16384");
}

}  // namespace

// True when no three of the four points are (nearly) collinear: a homography needs that.
static bool in_general_position(const std::array<cv::Point2f, 4>& p) {
  double scale = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) scale = std::max(scale, cv::norm(p[i] - p[j]));
  if (!(scale > 0.0)) return false;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      for (int k = j + 1; k < 4; ++k) {
        const cv::Point2f a = p[j] - p[i], b = p[k] - p[i];
        if (std::abs(static_cast<double>(a.x) * b.y - static_cast<double>(a.y) * b.x) < 1e-6 * scale * scale)
          return false;
      }
  return true;
}

cv::Mat perspective_transform(const std::array<cv::Point2f, 4>& src,
                              const std::array<cv::Point2f, 4>& dst) {
  if (!in_general_position(src) || !in_general_position(dst))
    throw std::invalid_argument("perspective_transform: the points are degenerate (three collinear or repeated)");
  const cv::Point2f s[4] = {src[0], src[1], src[2], src[3]};
  const cv::Point2f d[4] = {dst[0], dst[1], dst[2], dst[3]};
  cv::Mat h = cv::getPerspectiveTransform(s, d);
  if (h.empty() || !cv::checkRange(h))
    throw std::invalid_argument("perspective_transform: the points are degenerate (collinear?)");
  return h;
}

cv::Mat warp_perspective(const cv::Mat& image, const cv::Mat& h, int width, int height,
                         const cv::Scalar& border) {
  check_image(image, "warp_perspective");
  check_size(width, height, "warp_perspective");
  if (h.rows != 3 || h.cols != 3 || h.type() != CV_64F || !cv::checkRange(h))
    throw std::invalid_argument("warp_perspective: the homography must be a finite 3x3 float64 matrix");
  cv::Mat out;
  cv::warpPerspective(image, out, h, cv::Size(width, height), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      border);
  return out;
}

cv::Mat gaussian_blur(const cv::Mat& image, double sigma) {
  check_image(image, "gaussian_blur");
  if (!(sigma < 100.0)) throw std::invalid_argument("gaussian_blur: sigma must be below 100 px");
  if (sigma <= 0.0) return image.clone();
  cv::Mat out;
  cv::GaussianBlur(image, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  return out;
}

cv::Mat resize_image(const cv::Mat& image, int width, int height) {
  check_image(image, "resize_image");
  check_size(width, height, "resize_image");
  cv::Mat out;
  const bool shrinking = width < image.cols && height < image.rows;
  cv::resize(image, out, cv::Size(width, height), 0, 0, shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

cv::Mat load_bgr(const std::string& path) {
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw std::runtime_error("load_bgr: cannot read an image from " + path);
  return image;
}

}  // namespace baxter::vision
