// Board-extractor latency, single-threaded (cv::setNumThreads(1)), batch of one. Prints JSON:
//   extract_ms_<name>        one extract() with the extractor's buffers reused (the run-time path)
//   fresh_extractor_ms_<name>  baseline: a new BoardExtractor per image (every buffer allocated again)
//   extract_at_ms_<name>     tiles from known corners only (no detection)
// Images: a web2048 screenshot as it is, and the same seen through a perspective warp at 1280x800 and
// 640x400 (the hand camera's modes). Times are thread CPU milliseconds, median of repeated runs.
// Usage: bench_vision [repeats=200]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/board_extractor.h"
#include "vision/image_ops.h"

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
    std::printf(",\n  \"extract_ms_%s\": %.3f,\n  \"fresh_extractor_ms_%s\": %.3f,\n  \"extract_at_ms_%s\": %.3f",
                name.c_str(), reuse, name.c_str(), fresh, name.c_str(), at);
  }
  std::printf("\n}\n");
  return 0;
}
