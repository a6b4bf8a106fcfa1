// Whole games played in C++: the fast path for evaluation and benchmarks.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "game/board.h"
#include "game/expectimax.h"

namespace baxter::game {

struct GameRecord {
  uint64_t seed = 0;
  uint64_t score = 0;
  int moves = 0;
  int max_exponent = 0;
  // first_reach[e] = moves made when a tile of exponent e first appeared (0 if present at the start,
  // -1 if never reached).
  std::array<int, 16> first_reach{};
  double decision_s = 0;  // CPU seconds spent choosing moves (this thread's)
};

// Uniformly random legal moves until the game is over (or max_moves). The game's spawns come from
// Game(seed); the move choices from an independent stream derived from the same seed.
GameRecord play_random_game(uint64_t seed, int max_moves = -1);
// Expectimax moves until over (or max_moves).
GameRecord play_expectimax_game(uint64_t seed, const ExpectimaxSettings& s, int max_moves = -1);

// n_games random games with seeds seed, seed+1, ...; returns the total number of moves (steps) made.
uint64_t play_random_batch(int n_games, uint64_t seed, std::vector<GameRecord>* records = nullptr);

}  // namespace baxter::game
