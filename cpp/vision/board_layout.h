// Where the 16 cells lie on the 2048 board, as fractions of the board's side.
// The original web game draws a 500 px board with 15 px padding (desktop) or a 280 px board with
// 10 px padding (mobile): padding/side = 0.030 and 0.036. The canonical layout uses their mean; the
// cell crop keeps a margin inside each cell, so either layout's cells fall well inside their crop.
#pragma once

namespace baxter::vision {

struct BoardLayout {
  double padding = 0.033;  // gap between cells (and board border) / board side

  // Side of one cell, as a fraction of the board side.
  double cell_size() const { return (1.0 - 5.0 * padding) / 4.0; }
  // Distance between the starts of two neighbouring cells.
  double pitch() const { return (1.0 - padding) / 4.0; }
  // Left (or top) edge of cell column (or row) i, i in 0..3.
  double cell_start(int i) const { return padding + i * pitch(); }
  // Centre line of gap k (k = 0 is the border before cell 0, k = 4 the border after cell 3).
  double gap_centre(int k) const { return 0.5 * padding + k * pitch(); }
};

}  // namespace baxter::vision
