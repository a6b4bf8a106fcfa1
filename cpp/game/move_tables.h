// Row lookup tables: every 16-bit row's result when slid toward column 0 ("left") and toward column 3
// ("right"), the score it gains, and the same results spread over a column for "up" and "down".
// Built once (thread-safe static init), ~1.5 MB.
#pragma once
#include "game/board.h"

namespace baxter::game {

struct MoveTables {
  // rows[0][r]: row r slid toward c = 0 ("left"); rows[1][r]: toward c = 3 ("right").
  // Up and down are left and right on the transposed board: 256 KB of tables in all, which stays
  // in L2 cache, where per-column tables would not.
  Row rows[2][65536];
  uint32_t score[2][65536];  // score gained by that slide
};

const MoveTables& move_tables();

// Which row table an action uses (0 left-ward, 1 right-ward) and whether it works on columns.
// Computed without branches: a random direction each call must not cost a mispredicted jump.
inline int table_of(int action) { return (action ^ (action >> 1)) & 1; }  // right and down -> 1
inline Board vertical_mask(int action) { return Board{0} - Board((action & 1) == 0); }  // up, down

// Slides and merges; returns the board before any tile is added. Same board back = illegal move.
inline Board slide(const MoveTables& t, Board b, int action) {
  const Row* table = t.rows[table_of(action)];
  const Board v = vertical_mask(action);
  const Board x = (transpose(b) & v) | (b & ~v);
  const Board r = Board(table[x & 0xFFFF]) | (Board(table[(x >> 16) & 0xFFFF]) << 16) |
                  (Board(table[(x >> 32) & 0xFFFF]) << 32) | (Board(table[x >> 48]) << 48);
  return (transpose(r) & v) | (r & ~v);
}
inline uint32_t slide_gain(const MoveTables& t, Board b, int action) {
  const uint32_t* score = t.score[table_of(action)];
  const Board v = vertical_mask(action);
  const Board x = (transpose(b) & v) | (b & ~v);
  return score[x & 0xFFFF] + score[(x >> 16) & 0xFFFF] + score[(x >> 32) & 0xFFFF] + score[x >> 48];
}
inline Board slide(Board b, int action) { return slide(move_tables(), b, action); }
// Same, and adds the score gained (the sum of the merged tiles' new values) to *gain.
inline Board slide(Board b, int action, uint32_t* gain) {
  const MoveTables& t = move_tables();
  *gain += slide_gain(t, b, action);
  return slide(t, b, action);
}

inline bool is_legal(Board b, int action) { return slide(b, action) != b; }
// Bit a of the result is set when action a changes the board. Without the tables (a handful of bit
// operations, no memory): a move changes the board exactly when two neighbours along its axis are
// equal tiles below 32768 (two 32768s do not merge: a nibble holds no more), or one is empty and the
// other, on the side the tiles come from, is not.
inline int legal_mask(const MoveTables&, Board b) {
  constexpr Board kLow = 0x1111111111111111ULL;         // one bit a cell
  constexpr Board kRowPairs = 0x0111011101110111ULL;    // cell i with i + 1 beside it: columns 0..2
  constexpr Board kColumnPairs = 0x0000111111111111ULL; // cell i with i + 4 below it: rows 0..2
  const auto nonzero = [](Board x) {
    x |= x >> 1;
    x |= x >> 2;
    return x & kLow;
  };
  const Board full = nonzero(b);
  const Board mergeable = full & ~(b & (b >> 1) & (b >> 2) & (b >> 3));  // a tile, not 32768
  const Board equal_h = ~nonzero(b ^ (b >> 4)) & mergeable & kRowPairs;
  const Board equal_v = ~nonzero(b ^ (b >> 16)) & mergeable & kColumnPairs;
  const Board next_h = full >> 4, next_v = full >> 16;  // the neighbour to the right / below
  const bool up = ((~full & next_v) | equal_v) & kColumnPairs;
  const bool down = ((full & ~next_v) & kColumnPairs) | equal_v;
  const bool left = ((~full & next_h) | equal_h) & kRowPairs;
  const bool right = ((full & ~next_h) & kRowPairs) | equal_h;
  return up << kUp | right << kRight | down << kDown | left << kLeft;
}
inline int legal_mask(Board b) { return legal_mask(move_tables(), b); }
inline bool is_over(Board b) { return legal_mask(b) == 0; }

// Slides one row of exponents toward index 0 by the original game's rules (each tile merges at most
// once a move, the pair nearest the wall first). Exposed for tests; the tables are built from it.
Row slide_row_left(Row r, uint32_t* gain);

}  // namespace baxter::game
