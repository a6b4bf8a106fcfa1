// Row lookup tables: every 16-bit row's result when slid toward column 0 ("left") and toward column 3
// ("right"), the score it gains, and the same results spread over a column for "up" and "down".
// Built once (thread-safe static init), ~1.5 MB.
#pragma once
#include "game/board.h"

namespace baxter::game {

struct MoveTables {
  Row left[65536];        // row after sliding toward c = 0
  Row right[65536];       // row after sliding toward c = 3
  Board up_col[65536];    // XOR delta for a column (read top to bottom as a row) slid toward r = 0
  Board down_col[65536];  // ... toward r = 3
  uint32_t left_score[65536];   // score gained by sliding the row left
  uint32_t right_score[65536];  // ... right
};

const MoveTables& move_tables();

// Slides and merges; returns the board before any tile is added. Same board back = illegal move.
Board slide(Board b, int action);
// Same, and adds the score gained (the sum of the merged tiles' new values) to *gain.
Board slide(Board b, int action, uint32_t* gain);

inline bool is_legal(Board b, int action) { return slide(b, action) != b; }
// Bit a of the result is set when action a changes the board.
int legal_mask(Board b);
inline bool is_over(Board b) { return legal_mask(b) == 0; }

// Slides one row of exponents toward index 0 by the original game's rules (each tile merges at most
// once a move, the pair nearest the wall first). Exposed for tests; the tables are built from it.
Row slide_row_left(Row r, uint32_t* gain);

}  // namespace baxter::game
