// Many games stepped together, each with its own action, in one call: the engine behind the Gymnasium
// vector environment. Game i is exactly a Game(seed). A game that ended on a step (no move changes its
// board: terminated; or it has made max_steps steps: truncated) is started again by the next step,
// from the seed it is given then, instead of moving (Gymnasium's next-step autoreset); that step
// reports the new game's start with reward 0.
#pragma once
#include <cstdint>
#include <vector>

#include "game/game.h"

namespace baxter::game {

// Where a step writes: one entry (exponents and action_mask: one row) per game, owned by the caller.
struct BatchOut {
  uint8_t* exponents = nullptr;  // n x 16: the board's cells, row-major, 0 = empty, e = tile 2^e
  double* reward = nullptr;      // the score the move gained
  bool* terminated = nullptr;    // no move changes the board any more
  bool* truncated = nullptr;     // max_steps steps made and not terminated
  int8_t* action_mask = nullptr; // n x 4: 1 where that action changes the board
  int64_t* score = nullptr;
  int64_t* moves = nullptr;      // moves that changed the board, this game
  int64_t* max_tile = nullptr;   // the largest tile's value (0 on an empty board)
  bool* moved = nullptr;         // the action changed the board (true on a step that started a game)
  bool* started = nullptr;       // this step started a new game (from its seed) instead of moving
};

class GameBatch {
 public:
  // n games, none started yet; max_steps < 0: no truncation.
  explicit GameBatch(int n, int max_steps = -1);
  int size() const { return static_cast<int>(games_.size()); }
  int max_steps() const { return max_steps_; }

  // Starts game i as Game(seed) and writes its start into row i of out.
  void reset(int i, uint64_t seed, const BatchOut& out);
  // One step of every game: actions[i] in 0..3 (std::invalid_argument naming the first game whose
  // action is not, before any game changes); a game that ended on the previous step, or was never
  // started, starts as Game(seeds[i]) instead. Writes every row of out.
  void step(const int64_t* actions, const uint64_t* seeds, const BatchOut& out);
  const Game& game(int i) const;

 private:
  void write(int i, uint32_t gain, bool moved, bool started, const BatchOut& out);
  std::vector<Game> games_;
  std::vector<int64_t> steps_;  // steps of the current episode (no-ops count, as in Gymnasium's TimeLimit)
  std::vector<uint8_t> ended_;  // the game ended on its last step (or was never started)
  int max_steps_;
};

}  // namespace baxter::game
