// Many games stepped in one call with actions chosen by a learner, and what it stores and rewards from
// (the DQN trainer's batch collector). Game i is exactly a Game(seed) from its start; unlike GameBatch
// (the Gymnasium engine) nothing restarts on its own: the learner ends an episode where it decides (the
// goal tile, or no move left) and starts or restores each game itself.
#pragma once
#include <cstdint>
#include <vector>

#include "game/game.h"

namespace baxter::game {

// The four heuristics of one board (heuristics.h), in this order, as the reward reads them.
constexpr int kNumFeatures = 4;  // monotonicity, smoothness, free tiles, max value (exponent)

// Where a step writes, one entry (or row) per game, owned by the caller.
struct TransitionOut {
  uint64_t* bits = nullptr;        // the board after the move and its new tile
  int64_t* gain = nullptr;         // the score the move gained
  bool* moved = nullptr;           // the move changed the board (false for a game that sat the step out)
  bool* legal = nullptr;           // n x 4: the moves that change the board after
  double* features_before = nullptr;  // n x kNumFeatures: the heuristics of the board before the move
  double* features_after = nullptr;   // n x kNumFeatures: the same after it
  int64_t* score = nullptr;        // the game's score after the move
  int64_t* moves = nullptr;        // moves that changed the board, this game
};

class TransitionBatch {
 public:
  // n games, each Game(0) until started.
  explicit TransitionBatch(int n);
  int size() const { return static_cast<int>(games_.size()); }

  // Game i becomes Game(seed).
  void start(int i, uint64_t seed);
  // Game i becomes a copy of g (a game rebuilt from its seed and moves, to resume a run).
  void set_game(int i, const Game& g);
  const Game& game(int i) const;

  // Game i makes move actions[i] (0..3), or sits the step out where actions[i] is -1 (its row then
  // describes its board as it is). std::invalid_argument naming the first game whose action is neither,
  // before any game changes. Writes every row of out.
  void step(const int64_t* actions, const TransitionOut& out);

 private:
  std::vector<Game> games_;
};

}  // namespace baxter::game
