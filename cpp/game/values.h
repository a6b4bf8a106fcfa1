// Boards as tile values (0 = empty, 2, 4, ...), as users and the web game give them, and the general
// slide on values that also covers tiles the bitboard cannot hold (65536 and beyond).
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "game/board.h"

namespace baxter::game {

using Values = std::array<int64_t, 16>;  // row-major, row 0 at the top

// Throws std::invalid_argument naming the cell when a value is negative or not a power of two
// (or 1). `max_value` bounds the largest tile accepted.
void check_values(const Values& v, int64_t max_value);
// Values -> bitboard; throws std::invalid_argument for a tile above 32768 or an invalid tile.
Board to_board(const Values& v);
Values to_values(Board b);

// Slides and merges a board of values by the original rules. Returns the gain (sum of merged
// tiles' new values). Works for any power-of-two tile up to 2^62.
int64_t slide_values(const Values& in, int action, Values* out);

}  // namespace baxter::game
