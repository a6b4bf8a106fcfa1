// The 2048 board as a 64-bit bitboard: 4 bits a cell holding the tile's exponent (0 = empty,
// 1 = 2, 2 = 4, ..., 15 = 32768). Cell (row r, column c), row 0 at the top, lives at bits 4*(4r+c),
// so row r is the 16-bit word at bits 16r and column c = 0 is that word's lowest nibble.
#pragma once
#include <cstdint>

#include "game/direction.h"

namespace baxter::game {

using Board = uint64_t;
using Row = uint16_t;

// An action is a Direction (kUp .. kLeft), passed as its int.
constexpr int kNumActions = kNumDirections;
constexpr int kMaxExponent = 15;  // 32768: the largest tile a nibble holds

inline int cell(Board b, int index) { return static_cast<int>((b >> (4 * index)) & 0xF); }
inline int cell(Board b, int r, int c) { return cell(b, 4 * r + c); }
inline Board set_cell(Board b, int index, int exponent) {
  const int s = 4 * index;
  return (b & ~(Board{0xF} << s)) | (Board(exponent & 0xF) << s);
}
inline Row row(Board b, int r) { return static_cast<Row>(b >> (16 * r)); }

// Swaps rows and columns (cell (r,c) <-> (c,r)) with three masked shifts a level.
inline Board transpose(Board x) {
  const Board a1 = x & 0xF0F00F0FF0F00F0FULL;
  const Board a2 = x & 0x0000F0F00000F0F0ULL;
  const Board a3 = x & 0x0F0F00000F0F0000ULL;
  const Board a = a1 | (a2 << 12) | (a3 >> 12);
  const Board b1 = a & 0xFF00FF0000FF00FFULL;
  const Board b2 = a & 0x00FF00FF00000000ULL;
  const Board b3 = a & 0x00000000FF00FF00ULL;
  return b1 | (b2 >> 24) | (b3 << 24);
}

// Number of empty cells: fold every nibble to one bit "non-zero", then count.
inline int count_empty(Board b) {
  Board x = b | (b >> 1);
  x |= x >> 2;
  x &= 0x1111111111111111ULL;
  return 16 - __builtin_popcountll(x);
}

inline int max_exponent(Board b) {
  int m = 0;
  for (int i = 0; i < 16; ++i) {
    const int e = cell(b, i);
    m = e > m ? e : m;
  }
  return m;
}

// Number of distinct non-empty tile values on the board.
inline int count_distinct(Board b) {
  uint32_t seen = 0;
  for (int i = 0; i < 16; ++i) seen |= 1u << cell(b, i);
  return __builtin_popcount(seen & ~1u);
}

}  // namespace baxter::game
