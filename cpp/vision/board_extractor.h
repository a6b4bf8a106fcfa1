// Finds the 2048 board in a camera image and cuts it into 16 normalised tiles for the classifier.
//
//   (downscale) -> brightness -> blur -> Canny -> contours -> convex quadrilaterals,
//   largest first -> sides fitted to the contour -> sub-pixel corners from the image's edges along
//   the sides -> verified as the board (uniform gaps between the cells, cells standing out) ->
//   perspective warp of the grey image to a canonical square -> 4 x 4 cells, each cropped with a
//   margin, resized to tile_size^2 (area averaging) -> adaptive Gaussian normalisation.
//
// Detection does not depend on the channel order or on hue (a change of light changes both): edges
// are found on a brightness that weighs red and blue alike (as luminance would, with their mean
// weight), and the verification looks at structure, not colour. When the first pass finds no board,
// a second one looks for fainter edges (a washed-out frame). The channel order (`channels`) only
// weighs the luminance on which the corners are refined and the tiles cut (the classifier's input).
//
// Not finding the board is an answer, not an error: `found` is false and `reason` says why. Bad
// input (empty, wrong type) throws std::invalid_argument. Every image buffer (grey, edges, the
// rectified board, cells, tiles) lives in the extractor and is reused, so calls on images of one size
// allocate no image memory in steady state (what is left is small: OpenCV's contour lists and 3x3
// homographies); the returned reference stays valid until the next call. One extractor must not be
// used by two threads at once.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/board_layout.h"
#include "vision/channels.h"
#include "vision/board_verifier.h"
#include "vision/edge_refiner.h"
#include "vision/extractor_options.h"
#include "vision/quad.h"
#include "vision/quad_finder.h"
#include "vision/tile_normalizer.h"

namespace baxter::vision {

struct Extraction {
  bool found = false;
  std::string reason;        // empty when found
  Quad corners{};            // board corners in image pixels: TL, TR, BR, BL (valid when found)
  cv::Mat tiles;             // 16 x tile_size^2 CV_32F, row 4r + c = cell (r, c), values in [-1, 1]
  cv::Mat cells;             // 16 x tile_size^2 CV_8U: the same cells before normalisation
  int candidates = 0;        // quadrilaterals considered
  bool low_contrast = false; // found by the second, fainter-edge pass
  bool near = false;         // found by extract_near where it was expected (no search of the image)
  Verdict verdict;           // of the accepted board, or of the last candidate verified
};

class BoardExtractor {
 public:
  explicit BoardExtractor(const ExtractorOptions& options = ExtractorOptions{},
                          const BoardLayout& layout = BoardLayout{});

  // Finds the board in an 8-bit 3-channel image (CV_8UC3, channel order `channels`) and extracts
  // its tiles.
  const Extraction& extract(const cv::Mat& image, Channels channels = Channels::kBgr);

  // extract() where the board is expected at `expected` (TL, TR, BR, BL): the outline's edges are
  // refined from there and the board verified as extract() verifies a candidate, which skips the search
  // for candidates over the whole image (most of extract's time); when that fails or the refined corners
  // lie more than options.near_agreement_px from `expected`, it is extract(). `near` says which found it.
  const Extraction& extract_near(const cv::Mat& image, const Quad& expected, Channels channels = Channels::kBgr);

  // Extracts tiles from a board whose corners are known (TL, TR, BR, BL), without detection or
  // verification: for training-data augmentation (jittered corners) and for tests.
  const Extraction& extract_at(const cv::Mat& image, const Quad& corners, Channels channels = Channels::kBgr);

  const ExtractorOptions& options() const { return options_; }
  const BoardLayout& layout() const { return layout_; }

 private:
  void check_input(const cv::Mat& image) const;
  // One detection pass over the candidates of `small` (the downscaled image); true when found.
  bool detect(const cv::Mat& image, const cv::Mat& small, int factor, bool low_contrast, Channels channels,
              std::string& reason, bool& touched_border);
  // Refines candidate q (full-resolution pixels) and verifies it; true (and result_ filled) when it is
  // the board.
  bool accept(const cv::Mat& image, Quad q, double radius, bool low_contrast, Channels channels,
              std::string& reason, bool& touched_border);
  void cut_tiles(const cv::Mat& image, const Quad& corners, Channels channels);
  const Extraction& not_found(const std::string& reason);

  ExtractorOptions options_;
  BoardLayout layout_;
  QuadFinder finder_;
  EdgeRefiner refiner_;
  BoardVerifier verifier_;
  TileNormalizer normalizer_;
  Extraction result_;
  cv::Mat small_, small_grey_, grey_, scaled_, canonical_, cell_;
  std::vector<Quad> candidates_;
};

}  // namespace baxter::vision
