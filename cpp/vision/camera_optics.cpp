#include "vision/camera_optics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace baxter::vision {
namespace {

constexpr int kEncodeSteps = 16384;  // linear -> sRGB table: finer than one 8-bit step everywhere

const std::array<float, 256>& srgb_to_linear() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[i] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

const std::array<std::uint8_t, kEncodeSteps + 1>& linear_to_srgb() {
  static const std::array<std::uint8_t, kEncodeSteps + 1> table = [] {
    std::array<std::uint8_t, kEncodeSteps + 1> t{};
    for (int i = 0; i <= kEncodeSteps; ++i) {
      const double l = static_cast<double>(i) / kEncodeSteps;
      const double c = l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
      t[i] = static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * c), 0L, 255L));
    }
    return t;
  }();
  return table;
}

// Chromaticity of a Planckian radiator (Krystek's approximation, CIE 1960 uv, 1000-15000 K) as
// linear sRGB at unit Y.
cv::Vec3d planckian_rgb(double t) {
  const double u = (0.860117757 + 1.54118254e-4 * t + 1.28641212e-7 * t * t) /
                   (1.0 + 8.42420235e-4 * t + 7.08145163e-7 * t * t);
  const double v = (0.317398726 + 4.22806245e-5 * t + 4.20481691e-8 * t * t) /
                   (1.0 - 2.89741816e-5 * t + 1.61456053e-7 * t * t);
  const double d = 2.0 * u - 8.0 * v + 4.0;
  const double x = 3.0 * u / d, y = 2.0 * v / d;
  const double X = x / y, Y = 1.0, Z = (1.0 - x - y) / y;
  return {3.2406 * X - 1.5372 * Y - 0.4986 * Z, -0.9689 * X + 1.8758 * Y + 0.0415 * Z,
          0.0557 * X - 0.2040 * Y + 1.0570 * Z};
}

void require(bool ok, const char* field, const char* range) {
  if (!ok) throw std::invalid_argument(std::string("OpticsSettings.") + field + " must be " + range);
}

}  // namespace

cv::Vec3d planckian_tint(double kelvin) {
  if (!(kelvin >= 1000.0 && kelvin <= 15000.0))
    throw std::invalid_argument("planckian_tint: the colour temperature must be in 1000..15000 K, got " +
                                std::to_string(kelvin));
  const cv::Vec3d light = planckian_rgb(kelvin), white = planckian_rgb(6500.0);
  cv::Vec3d g(light[0] / white[0], light[1] / white[1], light[2] / white[2]);
  const double luminance = 0.2126 * g[0] + 0.7152 * g[1] + 0.0722 * g[2];
  return g / luminance;
}

CameraOptics::CameraOptics(const cv::Matx33d& k_render, cv::Size size) : k_render_(k_render), size_(size) {
  if (size.width < 2 || size.height < 2 || size.width > 8192 || size.height > 8192)
    throw std::invalid_argument("CameraOptics: the image size must be in 2..8192 px a side");
  if (!(k_render(0, 0) > 0.0 && k_render(1, 1) > 0.0) || k_render(2, 2) != 1.0 || k_render(2, 0) != 0.0 ||
      k_render(2, 1) != 0.0)
    throw std::invalid_argument("CameraOptics: k_render must be a pinhole intrinsic matrix (positive focal "
                                "lengths, last row 0 0 1)");
  map_x_.create(size, CV_32F);
  map_y_.create(size, CV_32F);
  remapped_.create(size, CV_8UC3);
  linear_.create(size, CV_32FC3);
  blurred_.create(size, CV_32FC3);
  noise_.create(size, CV_32FC3);
  out_.create(size, CV_8UC3);
}

void CameraOptics::check(const OpticsSettings& s) {
  require(s.focal_scale > 0.5 && s.focal_scale < 2.0, "focal_scale", "in (0.5, 2)");
  require(std::abs(s.cx_offset_px) < 1e4 && std::abs(s.cy_offset_px) < 1e4, "cx_offset_px/cy_offset_px",
          "finite and below 1e4 px");
  require(std::abs(s.k1) < 1.0 && std::abs(s.k2) < 1.0, "k1/k2", "in (-1, 1)");
  require(s.intensity >= 0.0 && s.intensity < 100.0, "intensity", "in [0, 100)");
  require(s.colour_temp_k >= 1000.0 && s.colour_temp_k <= 15000.0, "colour_temp_k", "in 1000..15000 K");
  require(s.glare >= 0.0 && s.glare < 100.0, "glare", "in [0, 100)");
  require(s.glare_sigma_px > 0.0 && s.glare_sigma_px < 1e4, "glare_sigma_px", "in (0, 1e4)");
  require(std::isfinite(s.glare_x_px) && std::isfinite(s.glare_y_px), "glare_x_px/glare_y_px", "finite");
  require(std::hypot(s.blur_dx_px, s.blur_dy_px) <= 200.0, "blur_dx_px/blur_dy_px", "at most 200 px long");
  require(s.ae_target > 0.0 && s.ae_target < 1.0, "ae_target", "in (0, 1)");
  require(std::abs(s.ae_bias_ev) <= 8.0, "ae_bias_ev", "in [-8, 8]");
  require(s.shot_noise >= 0.0 && s.shot_noise < 100.0, "shot_noise", "in [0, 100)");
  require(s.read_noise >= 0.0 && s.read_noise < 100.0, "read_noise", "in [0, 100)");
}

bool CameraOptics::geometry_ideal(const OpticsSettings& s) const {
  return s.focal_scale == 1.0 && s.cx_offset_px == 0.0 && s.cy_offset_px == 0.0 && s.k1 == 0.0 && s.k2 == 0.0;
}

bool CameraOptics::photometry_ideal(const OpticsSettings& s) const {
  return s.intensity == 1.0 && s.colour_temp_k == 6500.0 && s.glare == 0.0 && s.blur_dx_px == 0.0 &&
         s.blur_dy_px == 0.0 && !s.auto_exposure && s.shot_noise == 0.0 && s.read_noise == 0.0;
}

cv::Matx33d CameraOptics::true_intrinsics(const OpticsSettings& s) const {
  cv::Matx33d k = k_render_;
  k(0, 0) *= s.focal_scale;
  k(1, 1) *= s.focal_scale;
  k(0, 1) *= s.focal_scale;
  k(0, 2) += s.cx_offset_px;
  k(1, 2) += s.cy_offset_px;
  return k;
}

cv::Point2d CameraOptics::project(cv::Point2d p, const OpticsSettings& s) const {
  check(s);
  const cv::Matx33d& kr = k_render_;
  const double y = (p.y - kr(1, 2)) / kr(1, 1);
  const double x = (p.x - kr(0, 2) - kr(0, 1) * y) / kr(0, 0);
  const double r2 = x * x + y * y;
  const double f = 1.0 + s.k1 * r2 + s.k2 * r2 * r2;
  const cv::Matx33d k = true_intrinsics(s);
  return {k(0, 0) * x * f + k(0, 1) * y * f + k(0, 2), k(1, 1) * y * f + k(1, 2)};
}

void CameraOptics::build_maps(const OpticsSettings& s) {
  if (maps_valid_ && map_focal_ == s.focal_scale && map_cx_ == s.cx_offset_px && map_cy_ == s.cy_offset_px &&
      map_k1_ == s.k1 && map_k2_ == s.k2)
    return;
  // For every output pixel, the ray it sees (the distortion inverted by fixed-point iteration,
  // which converges for the few-percent distortion of a real lens), then where the render saw it.
  const cv::Matx33d k = true_intrinsics(s);
  const cv::Matx33d& kr = k_render_;
  for (int v = 0; v < size_.height; ++v) {
    float* mx = map_x_.ptr<float>(v);
    float* my = map_y_.ptr<float>(v);
    const double yd = (v - k(1, 2)) / k(1, 1);
    for (int u = 0; u < size_.width; ++u) {
      const double xd = (u - k(0, 2) - k(0, 1) * yd) / k(0, 0);
      double x = xd, y = yd;
      for (int it = 0; it < 20; ++it) {
        const double r2 = x * x + y * y;
        const double f = 1.0 + s.k1 * r2 + s.k2 * r2 * r2;
        const double nx = xd / f, ny = yd / f;
        const bool done = std::abs(nx - x) + std::abs(ny - y) < 1e-10;
        x = nx, y = ny;
        if (done) break;
      }
      mx[u] = static_cast<float>(kr(0, 0) * x + kr(0, 1) * y + kr(0, 2));
      my[u] = static_cast<float>(kr(1, 1) * y + kr(1, 2));
    }
  }
  map_focal_ = s.focal_scale, map_cx_ = s.cx_offset_px, map_cy_ = s.cy_offset_px;
  map_k1_ = s.k1, map_k2_ = s.k2;
  maps_valid_ = true;
}

void CameraOptics::blur(const OpticsSettings& s) {
  const double length = std::hypot(s.blur_dx_px, s.blur_dy_px);
  if (length < 0.05) {
    linear_.copyTo(blurred_);
    return;
  }
  // A line from -d/2 to +d/2 (the motion is centred on the mid-exposure position), each point
  // splatted bilinearly, normalised.
  const int hx = static_cast<int>(std::ceil(std::abs(s.blur_dx_px) / 2.0)) + 1;
  const int hy = static_cast<int>(std::ceil(std::abs(s.blur_dy_px) / 2.0)) + 1;
  kernel_.create(2 * hy + 1, 2 * hx + 1, CV_32F);
  kernel_.setTo(0.f);
  const int n = std::max(2, static_cast<int>(std::ceil(8.0 * length)));
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) / n - 0.5;
    const double x = hx + t * s.blur_dx_px, y = hy + t * s.blur_dy_px;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
    kernel_.at<float>(y0, x0) += (1 - fx) * (1 - fy);
    kernel_.at<float>(y0, x0 + 1) += fx * (1 - fy);
    kernel_.at<float>(y0 + 1, x0) += (1 - fx) * fy;
    kernel_.at<float>(y0 + 1, x0 + 1) += fx * fy;
  }
  kernel_ /= cv::sum(kernel_)[0];
  cv::filter2D(linear_, blurred_, CV_32F, kernel_, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
}

const cv::Mat& CameraOptics::apply(const cv::Mat& rendered, const OpticsSettings& s, Channels channels) {
  if (rendered.type() != CV_8UC3 || rendered.size() != size_)
    throw std::invalid_argument("CameraOptics.apply: the image must be " + std::to_string(size_.height) + " x " +
                                std::to_string(size_.width) + " x 3 uint8 (the size the optics were made for)");
  check(s);
  last_gain_ = 1.0;
  const bool geometry = !geometry_ideal(s), photometry = !photometry_ideal(s);
  if (!geometry && !photometry) {
    rendered.copyTo(out_);
    return out_;
  }
  const cv::Mat* source = &rendered;
  if (geometry) {
    build_maps(s);
    cv::remap(rendered, remapped_, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    source = &remapped_;
  }
  if (!photometry) {
    source->copyTo(out_);
    return out_;
  }
  // Linear light, x intensity, + glare (at its place in the true camera's image), x the light's tint.
  const auto& decode = srgb_to_linear();
  const cv::Vec3d tint_rgb = planckian_tint(s.colour_temp_k);
  const cv::Vec3f tint = channels == Channels::kRgb
                             ? cv::Vec3f(static_cast<float>(tint_rgb[0]), static_cast<float>(tint_rgb[1]),
                                         static_cast<float>(tint_rgb[2]))
                             : cv::Vec3f(static_cast<float>(tint_rgb[2]), static_cast<float>(tint_rgb[1]),
                                         static_cast<float>(tint_rgb[0]));
  const cv::Point2d glare_at = project({s.glare_x_px, s.glare_y_px}, s);
  const double sigma = s.glare_sigma_px * s.focal_scale;
  const double reach = 4.0 * sigma;
  const float intensity = static_cast<float>(s.intensity);
  for (int v = 0; v < size_.height; ++v) {
    const cv::Vec3b* in = source->ptr<cv::Vec3b>(v);
    cv::Vec3f* lin = linear_.ptr<cv::Vec3f>(v);
    const double dy = v - glare_at.y;
    const bool glare_row = s.glare > 0.0 && std::abs(dy) < reach;
    for (int u = 0; u < size_.width; ++u) {
      float g = 0.f;
      if (glare_row) {
        const double dx = u - glare_at.x;
        if (std::abs(dx) < reach) g = static_cast<float>(s.glare * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)));
      }
      for (int c = 0; c < 3; ++c) lin[u][c] = (intensity * decode[in[u][c]] + g) * tint[c];
    }
  }
  blur(s);
  // Auto-exposure: the gain that brings the frame's mean linear luminance to the target.
  float gain = 1.f;
  if (s.auto_exposure) {
    const cv::Scalar m = cv::mean(blurred_);
    const double luma = channels == Channels::kRgb ? 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2]
                                                   : 0.0722 * m[0] + 0.7152 * m[1] + 0.2126 * m[2];
    const double g = luma > 1e-6 ? s.ae_target / luma * std::exp2(s.ae_bias_ev) : 16.0;
    gain = static_cast<float>(std::clamp(g, 1.0 / 16.0, 16.0));
    last_gain_ = gain;
  }
  const bool noisy = s.shot_noise > 0.0 || s.read_noise > 0.0;
  if (noisy) {
    cv::RNG rng(s.seed);
    rng.fill(noise_, cv::RNG::NORMAL, 0.0, 1.0);
  }
  const auto& encode = linear_to_srgb();
  const float shot = static_cast<float>(s.shot_noise / 255.0);  // variance per linear unit
  const float read2 = static_cast<float>(s.read_noise * s.read_noise / (255.0 * 255.0));
  for (int v = 0; v < size_.height; ++v) {
    const cv::Vec3f* b = blurred_.ptr<cv::Vec3f>(v);
    const cv::Vec3f* n = noise_.ptr<cv::Vec3f>(v);
    cv::Vec3b* o = out_.ptr<cv::Vec3b>(v);
    for (int u = 0; u < size_.width; ++u) {
      for (int c = 0; c < 3; ++c) {
        float l = gain * b[u][c];
        if (noisy) l += n[u][c] * std::sqrt(shot * std::max(l, 0.f) + read2);
        const int i = static_cast<int>(std::lround(std::clamp(l, 0.f, 1.f) * kEncodeSteps));
        o[u][c] = encode[i];
      }
    }
  }
  return out_;
}

}  // namespace baxter::vision
