// One game of 2048 with the original web game's rules: two tiles to start; after every move that
// changes the board a 2 (p 0.9) or a 4 (p 0.1) appears in a uniformly random empty cell; the game is
// over when no move changes the board; play goes on past 2048 ("Keep going").
#pragma once
#include <cstdint>

#include "game/board.h"
#include "game/move_tables.h"
#include "game/rng.h"

namespace baxter::game {

class Game {
 public:
  // A new game: two tiles spawned from the seeded generator.
  explicit Game(uint64_t seed = 0);
  // A game that starts from the given board (no tiles added) with the generator seeded by seed.
  static Game from_board(Board b, uint64_t seed);

  // Slides, merges and, if the board changed, spawns a tile. Returns true when the board changed.
  bool step(int action, uint32_t* gain = nullptr);
  // Adds a tile to a uniformly random empty cell (no-op on a full board).
  void spawn();

  Board board() const { return board_; }
  uint64_t score() const { return score_; }
  int moves() const { return moves_; }
  bool over() const { return is_over(board_); }
  int legal() const { return legal_mask(board_); }
  int max_exponent() const { return game::max_exponent(board_); }
  // Move count at which a 2048 tile first appeared, or -1.
  int reached_2048_at() const { return reached_2048_at_; }
  const Xoshiro256& rng() const { return rng_; }
  Xoshiro256& rng() { return rng_; }

 private:
  struct Blank {};
  explicit Game(Blank) {}
  Board board_ = 0;
  uint64_t score_ = 0;
  int moves_ = 0;
  int reached_2048_at_ = -1;
  Xoshiro256 rng_;
};

// Adds a tile to a random empty cell of b using rng (2 with p 0.9, 4 with p 0.1).
Board spawn_tile(Board b, Xoshiro256& rng);

}  // namespace baxter::game
