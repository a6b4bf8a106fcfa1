// Board-extractor latency, single-threaded (cv::setNumThreads(1)), batch of one. Prints JSON:
//   extract_ms_<name>        one extract() with the extractor's buffers reused (the run-time path)
//   fresh_extractor_ms_<name>  baseline: a new BoardExtractor per image (every buffer allocated again)
//   extract_at_ms_<name>     tiles from known corners only (no detection)
//   extract_near_ms_<name>   extract_near() from the corners a third of a pixel off (where a robot
//                            that knows its camera expects the board): refine + verify, no search
//   extract_ms_camera_640x400_x1.4   the 640x400 view 1.4 times brighter (washed out: the second,
//                            fainter-edge detection pass runs)
//   optics_ms_640x400        CameraOptics.apply with distortion, light, glare, blur, auto-exposure, noise
//   locate_ms_640x400        ScreenLocalizer.locate: detection + PnP
// Images: a web2048 screenshot as it is, and the same seen through a perspective warp at 1280x800 and
// 640x400 (the hand camera's modes). Times are thread CPU milliseconds, median of repeated runs.
// Usage: bench_vision [repeats=200]
#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/board_extractor.h"
#include "vision/camera_optics.h"
#include "vision/image_ops.h"
#include "vision/screen_localizer.h"

namespace bv = baxter::vision;

namespace {

double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

template <class F>
double median_ms(int repeats, F&& f) {
  std::vector<double> t(repeats);
  for (int i = 0; i < repeats; ++i) {
    const double t0 = cpu_ms();
    f();
    t[i] = cpu_ms() - t0;
  }
  std::nth_element(t.begin(), t.begin() + repeats / 2, t.end());
  return t[repeats / 2];
}

cv::Mat camera_view(const cv::Mat& screenshot, int width, int height) {
  const std::array<cv::Point2f, 4> src = {cv::Point2f(0, 0), cv::Point2f(screenshot.cols, 0),
                                          cv::Point2f(screenshot.cols, screenshot.rows),
                                          cv::Point2f(0, screenshot.rows)};
  const float w = width, h = height;
  const std::array<cv::Point2f, 4> dst = {cv::Point2f(0.22f * w, 0.08f * h), cv::Point2f(0.74f * w, 0.12f * h),
                                          cv::Point2f(0.78f * w, 0.93f * h), cv::Point2f(0.2f * w, 0.9f * h)};
  return bv::warp_perspective(screenshot, bv::perspective_transform(src, dst), width, height,
                              cv::Scalar(70, 90, 120));
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(5, std::atoi(argv[1])) : 200;
  cv::setNumThreads(1);
  const std::filesystem::path shot =
      std::filesystem::path(BAXTER_SOURCE_DIR) / ".." / "shared" / "reference" / "web2048" / "0013.png";
  if (!std::filesystem::exists(shot)) {
    std::fprintf(stderr, "bench_vision: %s not found\n", shot.string().c_str());
    return 2;
  }
  const cv::Mat screenshot = bv::load_bgr(shot.string());
  const std::vector<std::pair<std::string, cv::Mat>> images = {
      {"screenshot_528x741", screenshot},
      {"camera_1280x800", camera_view(screenshot, 1280, 800)},
      {"camera_640x400", camera_view(screenshot, 640, 400)},
  };
  std::printf("{\n  \"repeats\": %d,\n  \"opencv_threads\": 1", repeats);
  bv::BoardExtractor extractor;
  for (const auto& [name, image] : images) {
    if (!extractor.extract(image).found) {
      std::fprintf(stderr, "bench_vision: no board found in %s\n", name.c_str());
      return 1;
    }
    const bv::Quad corners = extractor.extract(image).corners;
    const double reuse = median_ms(repeats, [&] { extractor.extract(image); });
    const double fresh = median_ms(std::max(5, repeats / 4), [&] {
      bv::BoardExtractor e;
      e.extract(image);
    });
    const double at = median_ms(repeats, [&] { extractor.extract_at(image, corners); });
    bv::Quad expected = corners;
    for (auto& p : expected) p += cv::Point2f(0.3f, -0.2f);
    if (!extractor.extract_near(image, expected).near) {
      std::fprintf(stderr, "bench_vision: extract_near did not find the board where expected in %s\n", name.c_str());
      return 1;
    }
    const double near = median_ms(repeats, [&] { extractor.extract_near(image, expected); });
    std::printf(",\n  \"extract_ms_%s\": %.3f,\n  \"fresh_extractor_ms_%s\": %.3f,\n  \"extract_at_ms_%s\": %.3f"
                ",\n  \"extract_near_ms_%s\": %.3f",
                name.c_str(), reuse, name.c_str(), fresh, name.c_str(), at, name.c_str(), near);
  }
  const cv::Mat& view = images[2].second;
  cv::Mat bright;
  cv::multiply(view, cv::Scalar::all(1.4), bright);
  if (!extractor.extract(bright).found) {
    std::fprintf(stderr, "bench_vision: no board found in the brightened 640x400 view\n");
    return 1;
  }
  std::printf(",\n  \"extract_ms_camera_640x400_x1.4\": %.3f",
              median_ms(repeats, [&] { extractor.extract(bright); }));
  const cv::Matx33d k(403.78, 0, 319.5, 0, 403.78, 199.5, 0, 0, 1);
  bv::CameraOptics optics(k, view.size());
  bv::OpticsSettings s;
  s.focal_scale = 1.01, s.cx_offset_px = 3.0, s.k1 = -0.02, s.intensity = 1.2, s.colour_temp_k = 4000.0;
  s.glare = 0.4, s.glare_x_px = 300, s.glare_y_px = 180, s.glare_sigma_px = 12.0, s.blur_dx_px = 2.0;
  s.auto_exposure = true, s.shot_noise = 0.03, s.read_noise = 0.5;
  std::printf(",\n  \"optics_ms_640x400\": %.3f",
              median_ms(std::max(5, repeats / 4), [&] { optics.apply(view, s, bv::Channels::kBgr); }));
  // The localizer needs a view that is a square's perspective image: the screenshot (on a wider
  // page) warped so that its board lands where a 56 mm board 17 cm from the camera, turned 0.1 rad,
  // would be seen.
  cv::Mat page;
  cv::copyMakeBorder(screenshot, page, 300, 300, 300, 300, cv::BORDER_CONSTANT, cv::Scalar(239, 248, 250));
  const bv::Extraction& on_page = extractor.extract(page);
  if (!on_page.found) {
    std::fprintf(stderr, "bench_vision: no board found in the padded screenshot\n");
    return 1;
  }
  const std::array<cv::Point2f, 4> board = {on_page.corners[0], on_page.corners[1], on_page.corners[2],
                                            on_page.corners[3]};
  std::array<cv::Point2f, 4> seen;
  const double c = std::cos(0.1), sn = std::sin(0.1), h = 0.028, z = 0.17;
  const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};  // image y down
  for (int i = 0; i < 4; ++i) {
    const double x = c * corners[i][0] - sn * corners[i][1], y = sn * corners[i][0] + c * corners[i][1];
    seen[i] = cv::Point2f(static_cast<float>(k(0, 0) * x / z + k(0, 2)), static_cast<float>(k(1, 1) * y / z + k(1, 2)));
  }
  const cv::Mat posed = bv::warp_perspective(page, bv::perspective_transform(board, seen), 640, 400,
                                             cv::Scalar(70, 90, 120));
  bv::ScreenLocalizer localizer(0.056, k, {});
  if (!localizer.locate(posed).found) {
    std::fprintf(stderr, "bench_vision: the posed 640x400 view was not located: %s\n",
                 localizer.locate(posed).reason.c_str());
    return 1;
  }
  std::printf(",\n  \"locate_ms_640x400\": %.3f", median_ms(repeats, [&] { localizer.locate(posed); }));
  std::printf("\n}\n");
  return 0;
}
