// What a real camera makes of the world's pinhole render: the true camera's own intrinsics and
// radial distortion (one remap), the light's intensity and colour temperature, a specular glare
// patch on the glass, motion blur along the image-plane motion during the exposure, auto-exposure,
// shot and read noise, and 8-bit sRGB output.
//
//   rendered (8-bit sRGB, pinhole K_render) -> remap to the true camera (K_true = K_render with the
//   focal length scaled and the principal point moved; distortion x_d = x (1 + k1 r^2 + k2 r^4))
//   -> linear light x intensity + glare, x the Planckian tint of the colour temperature (white
//   balance fixed for 6500 K) -> motion blur (a line kernel) -> auto-exposure gain (to the frame's
//   mean linear level) x 2^bias -> + noise, variance shot * signal + read^2 (8-bit linear DN) ->
//   sRGB, 8-bit.
//
// Stages whose settings are ideal are skipped, and all-ideal settings give the input back exactly.
// The same settings (seed included) give the same image. Pixel coordinates are OpenCV's: pixel (i, j)
// has its centre at (i, j). Buffers are owned by the optics and reused; the returned reference stays
// valid until the next call. One CameraOptics must not be used by two threads at once.
#pragma once
#include <cstdint>

#include <opencv2/core.hpp>

#include "vision/channels.h"

namespace baxter::vision {

struct OpticsSettings {
  // The true camera against the pinhole the image was rendered with.
  double focal_scale = 1.0;      // true focal length / rendered
  double cx_offset_px = 0.0;     // true principal point - rendered (output pixels)
  double cy_offset_px = 0.0;
  double k1 = 0.0, k2 = 0.0;     // radial distortion of the true camera (normalised coordinates)
  // Light.
  double intensity = 1.0;          // scales the scene's linear light
  double colour_temp_k = 6500.0;   // of the light; the camera's white balance is fixed for 6500 K
  double glare = 0.0;              // peak linear light of the glare patch (1 = full scale)
  double glare_x_px = 0.0;         // its centre in the rendered (pinhole) image
  double glare_y_px = 0.0;
  double glare_sigma_px = 10.0;    // its Gaussian sigma in the rendered image
  // Exposure.
  double blur_dx_px = 0.0;         // image displacement during the exposure (output pixels)
  double blur_dy_px = 0.0;
  bool auto_exposure = false;      // scale so that the frame's mean linear level is ae_target
  double ae_target = 0.45;
  double ae_bias_ev = 0.0;         // the auto-exposure's error (with auto_exposure)
  // Sensor.
  double shot_noise = 0.0;         // variance = shot_noise * signal, in 8-bit linear DN
  double read_noise = 0.0;         // standard deviation, 8-bit linear DN
  std::uint64_t seed = 0;          // of this frame's noise
};

// Linear RGB gains of a Planckian light at `kelvin` seen by a camera white-balanced for 6500 K,
// normalised to unit luminance (so the colour changes, the brightness does not). kelvin in
// [1000, 15000]; std::invalid_argument otherwise.
cv::Vec3d planckian_tint(double kelvin);

class CameraOptics {
 public:
  // k_render: intrinsics of the images that will be given (OpenCV convention); size: their size.
  CameraOptics(const cv::Matx33d& k_render, cv::Size size);

  // The camera's image of `rendered` (CV_8UC3, size as constructed, channel order `channels`).
  // std::invalid_argument on a wrong image or settings out of range (naming the field).
  const cv::Mat& apply(const cv::Mat& rendered, const OpticsSettings& settings, Channels channels);

  // Where a point at pinhole pixel p of the render lands in the true camera's image.
  cv::Point2d project(cv::Point2d p, const OpticsSettings& settings) const;

  // The true camera's intrinsics under these settings.
  cv::Matx33d true_intrinsics(const OpticsSettings& settings) const;

  // The auto-exposure gain of the last apply (1 without auto-exposure).
  double last_gain() const { return last_gain_; }

  cv::Size size() const { return size_; }

 private:
  static void check(const OpticsSettings& s);
  bool geometry_ideal(const OpticsSettings& s) const;
  bool photometry_ideal(const OpticsSettings& s) const;
  void build_maps(const OpticsSettings& s);
  void blur(const OpticsSettings& s);

  cv::Matx33d k_render_;
  cv::Size size_;
  cv::Mat map_x_, map_y_, remapped_, linear_, blurred_, noise_, out_, kernel_;
  double map_focal_ = 0.0, map_cx_ = 0.0, map_cy_ = 0.0, map_k1_ = 0.0, map_k2_ = 0.0;
  bool maps_valid_ = false;
  double last_gain_ = 1.0;
};

}  // namespace baxter::vision
