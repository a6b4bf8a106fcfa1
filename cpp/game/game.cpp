#include "game/game.h"

namespace baxter::game {

Board spawn_tile(Board b, Xoshiro256& rng) {
  // One bit per empty cell, at the cell's lowest nibble bit.
  Board x = b | (b >> 1);
  x |= x >> 2;
  Board empty = ~x & 0x1111111111111111ULL;
  const int n = __builtin_popcountll(empty);
  if (n == 0) return b;
  // One 64-bit draw: the high half picks the cell (Lemire's unbiased multiply-and-reject), the low
  // half the value (4 with probability 0.1).
  uint64_t r = rng.next();
  uint64_t m = (r >> 32) * static_cast<uint64_t>(n);
  if (static_cast<uint32_t>(m) < static_cast<uint32_t>(n)) {
    const uint32_t threshold = static_cast<uint32_t>(-n) % static_cast<uint32_t>(n);
    while (static_cast<uint32_t>(m) < threshold) m = (rng.next() >> 32) * static_cast<uint64_t>(n);
  }
  const int exponent = static_cast<uint32_t>(r) < 429496730u ? 2 : 1;  // 429496730 = ceil(0.1 * 2^32)
  for (uint64_t k = m >> 32; k > 0; --k) empty &= empty - 1;  // drop the k lowest empty cells
  return b | (empty & (0 - empty)) * static_cast<Board>(exponent);
}

Game::Game(uint64_t seed) : rng_(seed) {
  spawn();
  spawn();
}

Game Game::from_board(Board b, uint64_t seed) {
  Game g{Blank{}};
  g.rng_.reseed(seed);
  g.board_ = b;
  if (g.max_exponent() >= 11) g.reached_2048_at_ = 0;
  return g;
}

void Game::spawn() { board_ = spawn_tile(board_, rng_); }

bool Game::step(int action, uint32_t* gain) {
  uint32_t g = 0;
  const Board after = slide(board_, action, &g);
  if (gain) *gain = g;
  if (after == board_) return false;
  board_ = after;
  score_ += g;
  ++moves_;
  if (reached_2048_at_ < 0 && game::max_exponent(board_) >= 11) reached_2048_at_ = moves_;
  spawn();
  return true;
}

}  // namespace baxter::game
