#include "game/game.h"

namespace baxter::game {

Board spawn_tile(Board b, Xoshiro256& rng) {
  const int empty = count_empty(b);
  if (empty == 0) return b;
  uint32_t k = rng.below(static_cast<uint32_t>(empty));
  const int exponent = rng.below(10) == 0 ? 2 : 1;
  for (int i = 0; i < 16; ++i) {
    if (cell(b, i) != 0) continue;
    if (k-- == 0) return b | (Board(exponent) << (4 * i));
  }
  return b;  // unreachable: k < empty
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
