#include "vision/board_extractor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "vision/brightness.h"

namespace baxter::vision {
namespace {

double longest_side(const Quad& q) {
  double best = 0.0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f d = q[(i + 1) % 4] - q[i];
    best = std::max(best, static_cast<double>(std::hypot(d.x, d.y)));
  }
  return best;
}

void check_options(const ExtractorOptions& o) {
  if (o.tile_size < 4 || o.tile_size > 256)
    throw std::invalid_argument("ExtractorOptions.tile_size must be in 4..256");
  if (o.canonical_size < 4 * o.tile_size)
    throw std::invalid_argument("ExtractorOptions.canonical_size must be at least 4 * tile_size");
  if (!(o.cell_margin >= 0.0 && o.cell_margin < 0.3))
    throw std::invalid_argument("ExtractorOptions.cell_margin must be in [0, 0.3)");
  if (o.detect_max_side < 64) throw std::invalid_argument("ExtractorOptions.detect_max_side < 64");
  if (!(o.normalise_sigma > 0.0 && o.normalise_floor > 0.0 && o.normalise_clip > 0.0))
    throw std::invalid_argument("ExtractorOptions.normalise_* must be positive");
  if (o.max_candidates < 1) throw std::invalid_argument("ExtractorOptions.max_candidates < 1");
  if (!(o.near_radius_px > 0.0 && o.near_agreement_px > 0.0))
    throw std::invalid_argument("ExtractorOptions.near_radius_px and near_agreement_px must be positive");
}

}  // namespace

BoardExtractor::BoardExtractor(const ExtractorOptions& options, const BoardLayout& layout)
    : options_((check_options(options), options)),
      layout_(layout),
      finder_(options),
      refiner_(24, layout),
      verifier_(layout),
      normalizer_(options.tile_size, options.normalise_sigma, options.normalise_floor,
                  options.normalise_clip) {
  const int n = options_.tile_size * options_.tile_size;
  result_.tiles = cv::Mat::zeros(16, n, CV_32F);
  result_.cells = cv::Mat::zeros(16, n, CV_8U);
  canonical_.create(options_.canonical_size, options_.canonical_size, CV_8U);
  cell_.create(options_.tile_size, options_.tile_size, CV_8U);
  candidates_.reserve(options_.max_candidates);
}

void BoardExtractor::check_input(const cv::Mat& image) const {
  if (image.empty()) throw std::invalid_argument("BoardExtractor: the image is empty");
  if (image.type() != CV_8UC3)
    throw std::invalid_argument("BoardExtractor: the image must be 8-bit with 3 channels, got type " +
                                std::to_string(image.type()));
}

const Extraction& BoardExtractor::not_found(const std::string& reason) {
  result_.found = false;
  result_.reason = reason;
  result_.corners = Quad{};
  result_.tiles.setTo(0.f);
  result_.cells.setTo(0);
  return result_;
}

const Extraction& BoardExtractor::extract(const cv::Mat& image, Channels channels) {
  check_input(image);
  result_.candidates = 0;
  result_.low_contrast = false;
  result_.near = false;
  result_.verdict = Verdict{};
  if (image.rows < 32 || image.cols < 32) return not_found("image smaller than 32 x 32 px");
  // Edges are found on a downscaled copy; the full-resolution image is only sampled near the
  // board's sides (refinement) and converted to grey inside the board's bounding box (tiles).
  const int longest = std::max(image.rows, image.cols);
  // An integer factor: OpenCV's area-averaging fast path (a fractional one costs several times more).
  const int factor = (longest + options_.detect_max_side - 1) / options_.detect_max_side;
  const cv::Mat* source = &image;
  if (factor > 1) {
    cv::resize(image, small_, cv::Size(image.cols / factor, image.rows / factor), 0, 0, cv::INTER_AREA);
    source = &small_;
  }
  // Brightness weighed like luminance but with red and blue alike: the same for BGR and RGB.
  red_blue_brightness(*source, small_grey_);
  const cv::Mat* small = &small_grey_;
  std::string reason = "no quadrilateral outline of plausible size";
  bool touched_border = false;
  for (const bool low_contrast : {false, true}) {
    if (detect(image, *small, factor, low_contrast, channels, reason, touched_border)) return result_;
  }
  if (touched_border) return not_found("the board is cut off by the image border");
  return not_found(reason);
}

bool BoardExtractor::detect(const cv::Mat& image, const cv::Mat& small, int factor, bool low_contrast,
                            Channels channels, std::string& reason, bool& touched_border) {
  result_.candidates += finder_.find(small, candidates_, low_contrast);
  if (candidates_.empty()) return false;
  const double radius = 2.0 * factor + 2.0;
  if (reason == "no quadrilateral outline of plausible size") reason = "no candidate outline could be refined";
  for (Quad q : candidates_) {
    // Small pixel i covers full-resolution pixels factor*i .. factor*i + factor - 1.
    for (auto& p : q) p = p * static_cast<float>(factor) + cv::Point2f(0.5f, 0.5f) * static_cast<float>(factor - 1);
    if (accept(image, q, radius, low_contrast, channels, reason, touched_border)) return true;
  }
  return false;
}

bool BoardExtractor::accept(const cv::Mat& image, Quad q, double radius, bool low_contrast, Channels channels,
                            std::string& reason, bool& touched_border) {
  const float lo = static_cast<float>(options_.border_margin_px);
  const float hi_x = static_cast<float>(image.cols - 1 - options_.border_margin_px);
  const float hi_y = static_cast<float>(image.rows - 1 - options_.border_margin_px);
  if (!refiner_.refine(image, radius, q, channels)) return false;
  if (!is_convex(q) || side_ratio(q) < options_.min_side_ratio) {
    reason = "refined outline is not a plausible square";
    return false;
  }
  bool inside = true;
  for (const auto& p : q) inside = inside && p.x >= lo && p.y >= lo && p.x <= hi_x && p.y <= hi_y;
  if (!inside) {
    touched_border = true;
    return false;
  }
  result_.verdict = verifier_.verify(image, q);
  if (!result_.verdict.is_board) {
    reason = result_.verdict.reason;
    return false;
  }
  result_.found = true;
  result_.reason.clear();
  result_.corners = q;
  result_.low_contrast = low_contrast;
  cut_tiles(image, q, channels);
  return true;
}

const Extraction& BoardExtractor::extract_near(const cv::Mat& image, const Quad& expected, Channels channels) {
  check_input(image);
  bool finite = true;
  for (const auto& p : expected) finite = finite && std::isfinite(p.x) && std::isfinite(p.y);
  if (!finite) throw std::invalid_argument("BoardExtractor.extract_near: the expected corners must be finite");
  if (image.rows >= 32 && image.cols >= 32 && is_convex(expected)) {
    result_.candidates = 1;
    result_.low_contrast = false;
    result_.verdict = Verdict{};
    std::string reason;
    bool touched_border = false;
    if (accept(image, expected, options_.near_radius_px, false, channels, reason, touched_border)) {
      double off = 0.0;
      for (int i = 0; i < 4; ++i) {
        const cv::Point2f d = result_.corners[i] - expected[i];
        off = std::max(off, static_cast<double>(std::hypot(d.x, d.y)));
      }
      if (off <= options_.near_agreement_px) {
        result_.near = true;
        return result_;
      }
    }
  }
  return extract(image, channels);
}

const Extraction& BoardExtractor::extract_at(const cv::Mat& image, const Quad& corners, Channels channels) {
  check_input(image);
  if (!is_convex(corners))
    throw std::invalid_argument("BoardExtractor.extract_at: corners must form a convex quadrilateral");
  result_.found = true;
  result_.reason.clear();
  result_.corners = corners;
  result_.candidates = 0;
  result_.low_contrast = false;
  result_.near = false;
  result_.verdict = Verdict{};
  cut_tiles(image, corners, channels);
  return result_;
}

void BoardExtractor::cut_tiles(const cv::Mat& image, const Quad& corners, Channels channels) {
  const int s = options_.canonical_size;
  // Only the board's bounding box (plus a little) is converted to grey.
  float min_x = corners[0].x, max_x = min_x, min_y = corners[0].y, max_y = min_y;
  for (const auto& p : corners) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  // Warping a large board straight to the canonical size would alias (bilinear samples skip
  // pixels): first shrink by an integer factor k with area averaging (OpenCV's fast path), so that
  // what is left for the warp is less than 2x.
  const int k = std::max(1, static_cast<int>(longest_side(corners) / s));
  // (Corners may lie outside the image -- jittered training corners: the ROI is clipped and the
  // warp replicates the border.)
  const auto clamp_int = [](double v, int lo, int hi) {
    return static_cast<int>(std::clamp(v, static_cast<double>(lo), static_cast<double>(hi)));
  };
  const int left = clamp_int(std::floor(min_x) - 2 * k, 0, image.cols - 1);
  const int top = clamp_int(std::floor(min_y) - 2 * k, 0, image.rows - 1);
  const int right = clamp_int(std::ceil(max_x) + 2 * k, left + 1, image.cols);
  const int bottom = clamp_int(std::ceil(max_y) + 2 * k, top + 1, image.rows);
  const cv::Rect roi(left, top, right - left, bottom - top);
  // Luminance, weighted for the true channel order: the classifier was trained on it.
  cv::cvtColor(image(roi), grey_, channels == Channels::kRgb ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
  const cv::Mat* source = &grey_;
  if (k > 1 && grey_.cols >= k && grey_.rows >= k) {
    // A whole number of k x k blocks (the ROI may have been clipped by the image border).
    const cv::Rect blocks(0, 0, grey_.cols / k * k, grey_.rows / k * k);
    cv::resize(grey_(blocks), scaled_, cv::Size(blocks.width / k, blocks.height / k), 0, 0, cv::INTER_AREA);
    source = &scaled_;
  }
  // Image pixel x (centre at integer x) lies at (x - left - (k - 1) / 2) / k in the shrunk ROI.
  Quad c = corners;
  const float kf = static_cast<float>(source == &scaled_ ? k : 1);
  const float centre_shift = 0.5f * (kf - 1.f);
  for (auto& p : c) p = cv::Point2f((p.x - left - centre_shift) / kf, (p.y - top - centre_shift) / kf);
  const cv::Point2f src[4] = {c[0], c[1], c[2], c[3]};
  const cv::Point2f dst[4] = {{0.f, 0.f}, {float(s), 0.f}, {float(s), float(s)}, {0.f, float(s)}};
  const cv::Mat h = cv::getPerspectiveTransform(src, dst);
  cv::warpPerspective(*source, canonical_, h, canonical_.size(), cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  const double cell = layout_.cell_size();
  const double margin = options_.cell_margin * cell;
  const int side = std::max(1, static_cast<int>(std::lround((cell - 2.0 * margin) * s)));
  const int t = options_.tile_size;
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) {
      const int x0 = static_cast<int>(std::lround((layout_.cell_start(col) + margin) * s));
      const int y0 = static_cast<int>(std::lround((layout_.cell_start(r) + margin) * s));
      const cv::Rect roi(std::clamp(x0, 0, s - side), std::clamp(y0, 0, s - side), side, side);
      cv::resize(canonical_(roi), cell_, cv::Size(t, t), 0, 0, cv::INTER_AREA);
      const int i = 4 * r + col;
      std::copy(cell_.ptr<uchar>(0), cell_.ptr<uchar>(0) + t * t, result_.cells.ptr<uchar>(i));
      normalizer_.normalise(cell_, result_.tiles.ptr<float>(i));
    }
  }
}

}  // namespace baxter::vision
