// Decides whether a quadrilateral is the 2048 board: seen head-on (after rectification) the gaps
// between cells must have the board's colour (#bbada0, a low-saturation warm grey; compared as
// chromaticity so that brightness and exposure do not matter) and be uniform, and the cells must
// stand out from the gaps (even an empty cell is lighter than the board).
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/board_layout.h"
#include "vision/extractor_options.h"
#include "vision/quad.h"

namespace baxter::vision {

struct Verdict {
  bool is_board = false;
  std::string reason;       // why not, when is_board is false
  double colour_distance = 0.0;  // chromaticity distance of the gaps from the board colour
  int contrasting_cells = 0;     // cells whose mean differs clearly from the gaps
  double uniform_fraction = 0.0; // gap pixels close to the gaps' median brightness
  int uniform_segments = 0;      // of the 40 gap segments, those whose median is close to it
};

class BoardVerifier {
 public:
  BoardVerifier(const ExtractorOptions& options, const BoardLayout& layout);

  Verdict verify(const cv::Mat& bgr, const Quad& quad);

 private:
  ExtractorOptions options_;
  BoardLayout layout_;
  cv::Mat warped_;  // small rectified colour board, reused
  std::vector<cv::Vec3f> gap_pixels_;
  std::vector<int> segment_ends_;  // gap_pixels_ holds 40 segments back to back
  std::vector<float> channel_;
};

}  // namespace baxter::vision
