#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/camera_optics.h"

namespace bv = baxter::vision;

namespace {

const cv::Size kSize(640, 400);
const cv::Matx33d kRender(403.78, 0, 319.5, 0, 403.78, 199.5, 0, 0, 1);

cv::Mat random_image(int seed) {
  cv::Mat m(kSize, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, cv::Size(0, 0), 2.0);
  return m;
}

// A grey image with one bright Gaussian dot (sigma 1.5 px) at p.
cv::Mat dot_image(cv::Point2d p, int background = 40) {
  cv::Mat m(kSize, CV_8UC3, cv::Scalar::all(background));
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const double d2 = (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y);
      const int v = background + static_cast<int>(std::lround(200.0 * std::exp(-d2 / (2 * 1.5 * 1.5))));
      m.at<cv::Vec3b>(y, x) = cv::Vec3b::all(static_cast<uchar>(std::min(v, 255)));
    }
  return m;
}

// Intensity-weighted centroid of the pixels above the background, in a window around `near`.
cv::Point2d centroid(const cv::Mat& image, cv::Point2d near, int background = 40, int half = 12) {
  double sx = 0, sy = 0, sw = 0;
  for (int y = static_cast<int>(near.y) - half; y <= static_cast<int>(near.y) + half; ++y)
    for (int x = static_cast<int>(near.x) - half; x <= static_cast<int>(near.x) + half; ++x) {
      const double w = std::max(0, image.at<cv::Vec3b>(y, x)[1] - background - 1);
      sx += w * x, sy += w * y, sw += w;
    }
  return {sx / sw, sy / sw};
}

double srgb_to_linear(double c) {
  c /= 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

}  // namespace

TEST(CameraOptics, IdealSettingsGiveTheInputBackExactly) {
  bv::CameraOptics optics(kRender, kSize);
  const cv::Mat in = random_image(1);
  const cv::Mat& out = optics.apply(in, bv::OpticsSettings{}, bv::Channels::kRgb);
  EXPECT_EQ(cv::norm(in, out, cv::NORM_INF), 0.0);
  EXPECT_EQ(optics.last_gain(), 1.0);
}

TEST(CameraOptics, DistortionMovesAKnownPointWhereTheModelSays) {
  bv::CameraOptics optics(kRender, kSize);
  bv::OpticsSettings s;
  s.focal_scale = 1.02;
  s.cx_offset_px = 5.0;
  s.cy_offset_px = -3.0;
  s.k1 = -0.08;
  s.k2 = 0.02;
  // The model, independently: OpenCV's projection of the ray through the render's pixel with the
  // true camera's K and (k1, k2).
  const cv::Matx33d k_true = optics.true_intrinsics(s);
  EXPECT_NEAR(k_true(0, 0), 1.02 * 403.78, 1e-9);
  EXPECT_NEAR(k_true(0, 2), 324.5, 1e-9);
  for (const cv::Point2d p : {cv::Point2d(560, 80), cv::Point2d(100, 330), cv::Point2d(330, 210)}) {
    const cv::Point3d ray((p.x - kRender(0, 2)) / kRender(0, 0), (p.y - kRender(1, 2)) / kRender(1, 1), 1.0);
    std::vector<cv::Point2d> expected;
    cv::projectPoints(std::vector<cv::Point3d>{ray}, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(k_true),
                      std::vector<double>{s.k1, s.k2, 0.0, 0.0}, expected);
    const cv::Point2d model = optics.project(p, s);
    EXPECT_LT(cv::norm(model - expected[0]), 1e-9) << p;
    const cv::Mat& out = optics.apply(dot_image(p), s, bv::Channels::kRgb);
    const cv::Point2d seen = centroid(out, model);
    EXPECT_LT(cv::norm(seen - model), 0.05) << "dot at " << p << " seen at " << seen << ", model " << model;
    EXPECT_GT(cv::norm(model - p), 2.0) << "the settings must move the point measurably";
  }
}

TEST(CameraOptics, TheSameSeedGivesTheSameImageAndAnotherSeedAnother) {
  bv::CameraOptics optics(kRender, kSize);
  bv::OpticsSettings s;
  s.shot_noise = 0.05;
  s.read_noise = 1.0;
  s.intensity = 0.9;
  s.seed = 7;
  const cv::Mat in = random_image(2);
  const cv::Mat a = optics.apply(in, s, bv::Channels::kRgb).clone();
  const cv::Mat b = optics.apply(in, s, bv::Channels::kRgb).clone();
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  s.seed = 8;
  EXPECT_GT(cv::norm(a, optics.apply(in, s, bv::Channels::kRgb), cv::NORM_L1), 1000.0);
}

TEST(CameraOptics, NoiseHasTheModelledVariance) {
  bv::CameraOptics optics(kRender, kSize);
  bv::OpticsSettings s;
  s.shot_noise = 0.1;
  s.read_noise = 1.5;
  const int level = 186;  // linear 0.49: 125.5 DN
  const cv::Mat in(kSize, CV_8UC3, cv::Scalar::all(level));
  const cv::Mat& out = optics.apply(in, s, bv::Channels::kRgb);
  double sum = 0, sum2 = 0;
  const int n = kSize.area() * 3;
  for (int i = 0; i < n; ++i) {
    const double l = 255.0 * srgb_to_linear(out.data[i]);
    sum += l, sum2 += l * l;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  const double dn = 255.0 * srgb_to_linear(level);
  EXPECT_NEAR(mean, dn, 0.1);
  const double expected = std::sqrt(0.1 * dn + 1.5 * 1.5);  // 3.85 DN
  EXPECT_NEAR(sd, expected, 0.08 * expected);
}

TEST(CameraOptics, AutoExposureBringsTheMeanLevelToItsTargetTimesTheBias) {
  bv::CameraOptics optics(kRender, kSize);
  bv::OpticsSettings s;
  s.auto_exposure = true;
  s.ae_target = 0.3;
  const cv::Mat dark(kSize, CV_8UC3, cv::Scalar::all(60));  // linear 0.045
  for (const double bias : {0.0, 0.5, -0.5}) {
    s.ae_bias_ev = bias;
    const cv::Mat& out = optics.apply(dark, s, bv::Channels::kRgb);
    EXPECT_NEAR(srgb_to_linear(out.at<cv::Vec3b>(100, 100)[0]), 0.3 * std::exp2(bias), 0.004) << bias;
    EXPECT_NEAR(optics.last_gain(), 0.3 * std::exp2(bias) / srgb_to_linear(60), 1e-6);
  }
  // The light's intensity is what the auto-exposure undoes.
  s.ae_bias_ev = 0.0;
  const cv::Mat a = optics.apply(dark, s, bv::Channels::kRgb).clone();
  s.intensity = 1.4;
  EXPECT_LE(cv::norm(a, optics.apply(dark, s, bv::Channels::kRgb), cv::NORM_INF), 1.0);
}

TEST(CameraOptics, ColourTemperatureTintsWarmLightRedAndKeepsTheLuminance) {
  const cv::Vec3d neutral = bv::planckian_tint(6500.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(neutral[c], 1.0, 1e-12);
  const cv::Vec3d warm = bv::planckian_tint(3000.0), cool = bv::planckian_tint(8000.0);
  EXPECT_GT(warm[0], 1.3);
  EXPECT_LT(warm[2], 0.6);
  EXPECT_GT(cool[2], cool[0]);
  EXPECT_NEAR(0.2126 * warm[0] + 0.7152 * warm[1] + 0.0722 * warm[2], 1.0, 1e-12);
  // Applied in the image's channel order: a grey image under warm light is redder in R whichever
  // the order.
  bv::CameraOptics optics(kRender, kSize);
  bv::OpticsSettings s;
  s.colour_temp_k = 3000.0;
  const cv::Mat grey(kSize, CV_8UC3, cv::Scalar::all(128));
  const cv::Vec3b rgb = optics.apply(grey, s, bv::Channels::kRgb).at<cv::Vec3b>(10, 10);
  const cv::Vec3b bgr = optics.apply(grey, s, bv::Channels::kBgr).at<cv::Vec3b>(10, 10);
  EXPECT_GT(rgb[0], rgb[2]);
  EXPECT_EQ(rgb[0], bgr[2]);
  EXPECT_EQ(rgb[2], bgr[0]);
  EXPECT_THROW(bv::planckian_tint(500.0), std::invalid_argument);
}

TEST(CameraOptics, MotionBlurSpreadsAPointAlongTheMotionOnly) {
  bv::CameraOptics optics(kRender, kSize);
  const cv::Point2d p(320, 200);
  const cv::Mat in = dot_image(p);
  bv::OpticsSettings s;
  s.blur_dx_px = 12.0;
  const cv::Mat& out = optics.apply(in, s, bv::Channels::kRgb);
  // Along the motion the dot is now a 12 px streak; across it, as before.
  auto extent = [&](const cv::Mat& m, bool along) {
    int n = 0;
    for (int t = -20; t <= 20; ++t) {
      const cv::Vec3b v = along ? m.at<cv::Vec3b>(200, 320 + t) : m.at<cv::Vec3b>(200 + t, 320);
      if (v[1] > 55) ++n;
    }
    return n;
  };
  EXPECT_GE(extent(out, true), 12);
  EXPECT_LE(extent(out, false), extent(in, false));
  EXPECT_LT(cv::norm(centroid(out, p, 40, 18) - p), 0.1);  // centred on the mid-exposure position
}

TEST(CameraOptics, GlarePeaksWhereTheModelPutsIt) {
  bv::CameraOptics optics(kRender, kSize);
  bv::OpticsSettings s;
  s.k1 = -0.05;
  s.glare = 0.3;
  s.glare_x_px = 480;
  s.glare_y_px = 120;
  s.glare_sigma_px = 4.0;
  const cv::Mat in(kSize, CV_8UC3, cv::Scalar::all(40));
  const cv::Mat& out = optics.apply(in, s, bv::Channels::kRgb);
  const cv::Point2d model = optics.project({480, 120}, s);
  EXPECT_LT(cv::norm(centroid(out, model) - model), 0.1);
  EXPECT_GT(out.at<cv::Vec3b>(static_cast<int>(std::lround(model.y)), static_cast<int>(std::lround(model.x)))[0],
            120);
}

TEST(CameraOptics, BadInputNamesWhatIsWrong) {
  bv::CameraOptics optics(kRender, kSize);
  bv::OpticsSettings s;
  s.colour_temp_k = 200.0;
  try {
    optics.apply(random_image(3), s, bv::Channels::kRgb);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("colour_temp_k"), std::string::npos) << e.what();
  }
  EXPECT_THROW(optics.apply(cv::Mat(10, 10, CV_8UC3), bv::OpticsSettings{}, bv::Channels::kRgb),
               std::invalid_argument);
  EXPECT_THROW(bv::CameraOptics(cv::Matx33d(0, 0, 1, 0, 1, 1, 0, 0, 1), kSize), std::invalid_argument);
}
