// Small image utilities the Python side needs (it must not import cv2): making camera-like test
// and training images from screenshots. Inputs are 8-bit, 1 or 3 channels; bad input throws
// std::invalid_argument naming the argument.
#pragma once
#include <array>

#include <opencv2/core.hpp>

namespace baxter::vision {

// 3x3 homography taking the 4 source points to the 4 destination points.
cv::Mat perspective_transform(const std::array<cv::Point2f, 4>& src,
                              const std::array<cv::Point2f, 4>& dst);

// Warps `image` by the 3x3 homography h (image -> output coordinates) into width x height, bilinear,
// filling outside pixels with `border` (per channel, BGR order for colour images).
cv::Mat warp_perspective(const cv::Mat& image, const cv::Mat& h, int width, int height,
                         const cv::Scalar& border);

// Gaussian blur with the given sigma in pixels (sigma <= 0 returns a copy).
cv::Mat gaussian_blur(const cv::Mat& image, double sigma);

// Resize to width x height; area averaging when shrinking, bilinear when enlarging.
cv::Mat resize_image(const cv::Mat& image, int width, int height);

// Loads an image file as 8-bit BGR; throws std::runtime_error naming the path if it cannot.
cv::Mat load_bgr(const std::string& path);

}  // namespace baxter::vision
