// Expectimax search: max nodes over the four moves, chance nodes over every empty cell x {2: 0.9,
// 4: 0.1}. Depth adapts to the board (distinct tiles - 2, at least min_depth, at most max_depth), and
// a search that turned out cheap (a crowded board: few spawn cells, few legal moves) is repeated
// deeper; branches whose probability falls below prob_cutoff are scored by the static evaluation; a
// transposition table shares results between paths that reach the same board.
#pragma once
#include <cstdint>
#include <vector>

#include "game/board.h"

namespace baxter::game {

struct ExpectimaxSettings {
  // Depth counts chance layers below the move being scored (the move itself is not counted), so
  // depth 3 looks four moves ahead in all.
  int min_depth = 3;            // searched at least this deep
  int max_depth = 4;            // at most this deep; 4 keeps a move near 5 ms on one core
  double prob_cutoff = 1e-4;    // chance branches less likely than this are evaluated, not searched
  int cache_depth = 15;         // transposition table used for nodes shallower than this
  double time_budget_s = 0;     // > 0: iterative deepening from min_depth until the budget is spent
  // Deepening of cheap searches: a finished search that evaluated fewer than extend_nodes positions
  // is repeated one level deeper, up to extend_max_depth. One level more costs about 4-5x, so this
  // spends time only where the board is crowded - where games are lost - and a crowded board is
  // cheap to search. Counted in positions, not seconds, so that a game replays identically on any
  // machine. 0 disables it.
  uint64_t extend_nodes = 80000;
  int extend_max_depth = 6;
};

struct ExpectimaxResult {
  int action = -1;        // -1 when no move is legal
  double value = 0;       // expected evaluation of the chosen move
  double values[4] = {0, 0, 0, 0};  // per action (0 for illegal)
  int depth = 0;          // depth of the last completed search
  uint64_t nodes = 0;     // evaluated positions, over all the depths searched
};

// The search's static evaluation: a row-table heuristic (free cells, mergeable neighbours,
// monotonicity of exponents raised to a power, a penalty on large tiles away from the walls) summed
// over rows and columns, plus a constant so that a lost board (0) is always the worst.
double expectimax_eval(Board b);

class Expectimax {
 public:
  explicit Expectimax(const ExpectimaxSettings& s = ExpectimaxSettings{});
  ExpectimaxResult search(Board b);
  const ExpectimaxSettings& settings() const { return settings_; }

 private:
  struct Entry {
    Board board;
    float value;
    uint16_t generation;
    uint8_t depth;
  };
  double max_node(Board b, double prob, int depth);
  double chance_node(Board b, double prob, int depth);
  Entry* lookup(Board b);

  ExpectimaxSettings settings_;
  std::vector<Entry> table_;
  uint16_t generation_ = 0;
  int depth_limit_ = 0;
  uint64_t nodes_ = 0;
};

}  // namespace baxter::game
