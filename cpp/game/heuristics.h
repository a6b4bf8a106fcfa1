// The paper's four board heuristics (after the classic 2048 AI the paper cites), computed on tile
// exponents so that a 2 -> 4 difference weighs like 1024 -> 2048:
//  - monotonicity: how far rows and columns are from being sorted; 0 when every line is monotone,
//    more negative otherwise. For each axis the better of the two directions counts.
//  - smoothness: minus the sum of exponent differences between each tile and its nearest tile to the
//    right and below (empties skipped); 0 when neighbours are equal.
//  - free tiles: the number of empty cells.
//  - max value: the largest exponent.
#pragma once
#include "game/board.h"

namespace baxter::game {

double monotonicity(Board b);
double smoothness(Board b);
int free_tiles(Board b);
int max_value(Board b);

// Weights of the weighted evaluation; defaults are those of the classic AI the paper's shaping
// follows (smoothness 0.1, monotonicity 1.0, log free tiles 2.7, max value 1.0).
struct EvalWeights {
  double monotonicity = 1.0;
  double smoothness = 0.1;
  double free_tiles = 2.7;  // multiplies log(free tiles + 1): the first free cells matter most
  double max_value = 1.0;
};

double evaluate(Board b, const EvalWeights& w = EvalWeights{});

}  // namespace baxter::game
