#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "reference_images.h"
#include "vision/board_extractor.h"
#include "vision/image_ops.h"

namespace bv = baxter::vision;
using bv::testing::web2048_dir;
using bv::testing::web2048_image;

namespace {

// Board bounding boxes [x, y, w, h] from meta.json, read with a tiny scan (no JSON library here).
std::vector<cv::Rect2d> read_board_boxes() {
  std::ifstream in((web2048_dir() / "meta.json").string());
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<cv::Rect2d> boxes(100);
  for (int i = 0; i < 100; ++i) {
    char key[32];
    std::snprintf(key, sizeof(key), "\"%04d.png\"", i);
    const size_t at = text.find(key);
    if (at == std::string::npos) throw std::runtime_error(std::string("meta.json lacks ") + key);
    const size_t box = text.find("\"board_bbox_px\"", at);
    const size_t open = text.find('[', box);
    double v[4];
    if (std::sscanf(text.c_str() + open, "[%lf, %lf, %lf, %lf]", &v[0], &v[1], &v[2], &v[3]) != 4)
      throw std::runtime_error(std::string("cannot parse board_bbox_px of ") + key);
    boxes[i] = cv::Rect2d(v[0], v[1], v[2], v[3]);
  }
  return boxes;
}

// The box's corners in the extractor's convention: pixel centres at integer coordinates, so the
// edge of a box that starts at pixel x is at x - 0.5.
bv::Quad box_corners(const cv::Rect2d& b) {
  const float x0 = b.x - 0.5, y0 = b.y - 0.5, x1 = b.x + b.width - 0.5, y1 = b.y + b.height - 0.5;
  return {cv::Point2f(x0, y0), cv::Point2f(x1, y0), cv::Point2f(x1, y1), cv::Point2f(x0, y1)};
}

double max_corner_error(const bv::Quad& a, const bv::Quad& b) {
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
  return worst;
}

#define SKIP_WITHOUT_REFERENCE()                                                          \
  if (!std::filesystem::exists(web2048_dir() / "meta.json"))                              \
  GTEST_SKIP() << "reference screenshots not found at " << web2048_dir()

}  // namespace

TEST(BoardExtractor, FindsEveryWebGameBoardWithinTwoPixels) {
  SKIP_WITHOUT_REFERENCE();
  const auto boxes = read_board_boxes();
  bv::BoardExtractor extractor;
  for (int i = 0; i < 100; ++i) {
    const cv::Mat image = bv::load_bgr(web2048_image(i));
    const bv::Extraction& e = extractor.extract(image);
    ASSERT_TRUE(e.found) << "image " << i << ": " << e.reason;
    EXPECT_LT(max_corner_error(e.corners, box_corners(boxes[i])), 2.0) << "image " << i;
    EXPECT_EQ(e.tiles.rows, 16);
    EXPECT_EQ(e.tiles.cols, 32 * 32);
  }
}

TEST(BoardExtractor, EmptyCellsAreFlatAndTilesHaveContrast) {
  SKIP_WITHOUT_REFERENCE();
  // 0007.png is an all-empty board, 0013.png a full one.
  bv::BoardExtractor extractor;
  for (int index : {7, 13}) {
    const bv::Extraction& e = extractor.extract(bv::load_bgr(web2048_image(index)));
    ASSERT_TRUE(e.found) << e.reason;
    for (int cell = 0; cell < 16; ++cell) {
      cv::Scalar mean, stddev;
      cv::meanStdDev(e.tiles.row(cell), mean, stddev);
      if (index == 7) {
        EXPECT_LT(stddev[0], 0.05) << "empty cell " << cell;
      } else {
        EXPECT_GT(stddev[0], 0.15) << "tile " << cell;
      }
    }
  }
}

TEST(BoardExtractor, FollowsAPerspectiveWarp) {
  SKIP_WITHOUT_REFERENCE();
  const auto boxes = read_board_boxes();
  const cv::Mat image = bv::load_bgr(web2048_image(13));
  const cv::Size out_size(700, 600);
  // Camera seen from an angle: the image's corners go to a trapezoid.
  const std::array<cv::Point2f, 4> src = {cv::Point2f(0, 0), cv::Point2f(image.cols, 0),
                                          cv::Point2f(image.cols, image.rows), cv::Point2f(0, image.rows)};
  const std::array<cv::Point2f, 4> dst = {cv::Point2f(120, 40), cv::Point2f(560, 70),
                                          cv::Point2f(610, 560), cv::Point2f(70, 520)};
  const cv::Mat h = bv::perspective_transform(src, dst);
  const cv::Mat warped = bv::warp_perspective(image, h, out_size.width, out_size.height,
                                              cv::Scalar(60, 60, 60));
  bv::BoardExtractor extractor;
  const bv::Extraction& e = extractor.extract(warped);
  ASSERT_TRUE(e.found) << e.reason;
  std::vector<cv::Point2f> truth(4), mapped;
  const bv::Quad b = box_corners(boxes[13]);
  for (int i = 0; i < 4; ++i) truth[i] = b[i];
  cv::perspectiveTransform(truth, mapped, h);
  for (int i = 0; i < 4; ++i) EXPECT_LT(cv::norm(e.corners[i] - mapped[i]), 2.0) << "corner " << i;
}

TEST(BoardExtractor, BlankAndNoiseImagesHaveNoBoard) {
  bv::BoardExtractor extractor;
  for (int level : {0, 128, 255}) {
    const bv::Extraction& e = extractor.extract(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(level)));
    EXPECT_FALSE(e.found);
    EXPECT_FALSE(e.reason.empty());
  }
  cv::Mat noise(480, 640, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  EXPECT_FALSE(extractor.extract(noise).found);
}

TEST(BoardExtractor, ABoardCutByTheImageBorderIsNotFound) {
  SKIP_WITHOUT_REFERENCE();
  const auto boxes = read_board_boxes();
  const cv::Mat image = bv::load_bgr(web2048_image(13));
  const cv::Rect2d b = boxes[13];
  // Keep the left half of the board only, and the top half only.
  const cv::Mat left = image(cv::Rect(0, 0, static_cast<int>(b.x + b.width / 2), image.rows)).clone();
  const cv::Mat top = image(cv::Rect(0, 0, image.cols, static_cast<int>(b.y + b.height / 2))).clone();
  bv::BoardExtractor extractor;
  EXPECT_FALSE(extractor.extract(left).found);
  EXPECT_FALSE(extractor.extract(top).found);
  // A sliver cut off one side (10% of the board) must not be found either.
  const cv::Mat sliver = image(cv::Rect(0, 0, static_cast<int>(b.x + 0.9 * b.width), image.rows)).clone();
  EXPECT_FALSE(extractor.extract(sliver).found);
}

TEST(BoardExtractor, ReusesItsBuffersAcrossCalls) {
  SKIP_WITHOUT_REFERENCE();
  bv::BoardExtractor extractor;
  const cv::Mat image = bv::load_bgr(web2048_image(3));
  const bv::Extraction& first = extractor.extract(image);
  ASSERT_TRUE(first.found);
  const void* tiles = first.tiles.data;
  const void* cells = first.cells.data;
  for (int i = 0; i < 3; ++i) {
    const bv::Extraction& again = extractor.extract(image);
    EXPECT_EQ(again.tiles.data, tiles);
    EXPECT_EQ(again.cells.data, cells);
  }
}

TEST(BoardExtractor, ExtractAtGivesTheSameTilesAsDetection) {
  SKIP_WITHOUT_REFERENCE();
  bv::BoardExtractor extractor;
  const cv::Mat image = bv::load_bgr(web2048_image(13));
  const bv::Extraction& e = extractor.extract(image);
  ASSERT_TRUE(e.found);
  const cv::Mat detected = e.tiles.clone();
  const bv::Quad corners = e.corners;
  const bv::Extraction& at = extractor.extract_at(image, corners);
  EXPECT_LT(cv::norm(at.tiles, detected, cv::NORM_INF), 1e-6);
}

TEST(BoardExtractor, BadInputThrowsInvalidArgument) {
  bv::BoardExtractor extractor;
  EXPECT_THROW(extractor.extract(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(extractor.extract(cv::Mat(64, 64, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(extractor.extract(cv::Mat(64, 64, CV_32FC3, cv::Scalar(0))), std::invalid_argument);
  const bv::Quad dart = {cv::Point2f(0, 0), cv::Point2f(10, 5), cv::Point2f(20, 0), cv::Point2f(10, 20)};
  EXPECT_THROW(extractor.extract_at(cv::Mat(64, 64, CV_8UC3, cv::Scalar(0)), dart), std::invalid_argument);
  bv::ExtractorOptions bad;
  bad.tile_size = 2;
  EXPECT_THROW(bv::BoardExtractor{bad}, std::invalid_argument);
}

TEST(BoardExtractor, TinyImagesAreNotFoundRatherThanErrors) {
  bv::BoardExtractor extractor;
  const bv::Extraction& e = extractor.extract(cv::Mat(10, 300, CV_8UC3, cv::Scalar::all(90)));
  EXPECT_FALSE(e.found);
  EXPECT_NE(e.reason.find("smaller"), std::string::npos);
}

// Random images of random sizes made of noise, rectangles (some board-coloured), lines and blobs:
// the extractor must return (found or not) without crashing or throwing.
TEST(BoardExtractorFuzz, RandomImagesNeverCrashOrThrow) {
  bv::BoardExtractor extractor;
  cv::RNG rng(20481);
  for (int trial = 0; trial < 300; ++trial) {
    const int w = rng.uniform(1, 900), h = rng.uniform(1, 700);
    cv::Mat image(h, w, CV_8UC3);
    if (rng.uniform(0, 3) == 0) {
      rng.fill(image, cv::RNG::UNIFORM, 0, 256);
    } else {
      image.setTo(cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256)));
    }
    const int shapes = rng.uniform(0, 30);
    for (int s = 0; s < shapes; ++s) {
      const cv::Scalar colour = rng.uniform(0, 2) ? cv::Scalar(160, 173, 187)
                                                  : cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256),
                                                               rng.uniform(0, 256));
      const cv::Point a(rng.uniform(-50, w + 50), rng.uniform(-50, h + 50));
      const cv::Point b(rng.uniform(-50, w + 50), rng.uniform(-50, h + 50));
      switch (rng.uniform(0, 4)) {
        case 0: cv::rectangle(image, a, b, colour, cv::FILLED); break;
        case 1: cv::line(image, a, b, colour, rng.uniform(1, 8)); break;
        case 2: cv::circle(image, a, rng.uniform(1, 200), colour, cv::FILLED); break;
        default: {
          std::vector<cv::Point> poly = {a, b, cv::Point(rng.uniform(0, w + 1), rng.uniform(0, h + 1)),
                                         cv::Point(rng.uniform(0, w + 1), rng.uniform(0, h + 1))};
          cv::fillConvexPoly(image, poly, colour);
        }
      }
    }
    if (rng.uniform(0, 2)) cv::GaussianBlur(image, image, cv::Size(0, 0), rng.uniform(0.3, 4.0));
    ASSERT_NO_THROW({
      const bv::Extraction& e = extractor.extract(image);
      if (e.found) {
        EXPECT_TRUE(e.reason.empty());
        for (int i = 0; i < 16 * 32 * 32; ++i) {
          const float v = e.tiles.ptr<float>(0)[i];
          ASSERT_TRUE(v >= -1.f && v <= 1.f);
        }
      } else {
        EXPECT_FALSE(e.reason.empty());
      }
    }) << "trial " << trial << " size " << w << "x" << h;
  }
}
