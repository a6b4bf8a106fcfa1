// Decides whether a quadrilateral is the 2048 board from its structure alone, not its colour (which a
// change of light, white balance or channel order changes): seen head-on (after rectification) the
// gaps between the cells must be uniform -- most of the 40 gap segments (between two cells, or a cell
// and the border) as bright as their neighbours, so that light varying smoothly across the board is
// allowed -- and the cells must stand out from the gaps
// (even an empty cell is lighter than the board), and each gap must differ from the cells on both
// sides of it along its length (one tile or a picture has "gaps" of the same stuff). Brightness is the mean of the three channels and
// contrasts are colour distances, so the channel order does not matter; tolerances are relative to
// the gaps' brightness, so exposure does not either. Clipped (white) pixels -- a glare patch -- carry
// no information and are left out; enough of the board must remain. A glare patch also whitens the
// board around what it clips, so that gaps and cells there look alike: a quadrilateral that fails
// where a patch clips a good part of it is looked at again with the patch's surroundings left out too
// (and the contrasting cells counted in proportion to the cells left).
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/board_layout.h"
#include "vision/quad.h"

namespace baxter::vision {

struct Verdict {
  bool is_board = false;
  std::string reason;            // why not, when is_board is false
  int contrasting_cells = 0;     // cells whose mean colour differs clearly from the gaps
  double uniform_fraction = 0.0; // unclipped gap pixels close to their segment's median brightness
  int valid_segments = 0;        // of the 40 gap segments, those mostly unclipped
  int uniform_segments = 0;      // of those, the ones whose median is close to their neighbours'
  int distinct_segments = 0;     // of those, the ones whose colour differs from the cells beside them
};

class BoardVerifier {
 public:
  explicit BoardVerifier(const BoardLayout& layout);

  // image: 8-bit, 3 channels in any order.
  Verdict verify(const cv::Mat& image, const Quad& quad);

 private:
  // The checks on warped_, leaving out the pixels of clipped_; `glare`: clipped_ is a glare patch's
  // neighbourhood, and the cells in it are left out too.
  Verdict check(bool glare);
  // Per-channel median of the rectified board along row (horizontal) or column `line`, from a to b;
  // (-1, -1, -1) when most of it is clipped.
  cv::Vec3f segment_median(bool horizontal, int line, int a, int b);

  BoardLayout layout_;
  cv::Mat warped_;  // small rectified colour board, reused
  cv::Mat clipped_, unclipped_, glare_kernel_;  // pixels left out (255)
  std::vector<cv::Vec3f> gap_pixels_;
  std::vector<int> segment_ends_;  // gap_pixels_ holds 40 segments back to back
  std::vector<cv::Point2f> segment_mid_;  // each segment's middle, in board sides
  std::vector<float> segment_level_;      // each segment's median brightness, -1 when clipped
  std::vector<float> channel_;
};

}  // namespace baxter::vision
