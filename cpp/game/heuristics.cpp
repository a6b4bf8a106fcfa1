#include "game/heuristics.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace baxter::game {

double monotonicity(Board b) {
  // totals[0]/[1]: decreasing/increasing penalties along rows (left to right); [2]/[3] along columns.
  double totals[4] = {0, 0, 0, 0};
  for (int axis = 0; axis < 2; ++axis) {
    const Board x = axis == 0 ? b : transpose(b);
    for (int r = 0; r < 4; ++r) {
      int current = 0;
      int next = current + 1;
      while (next < 4) {
        while (next < 4 && cell(x, r, next) == 0) ++next;
        if (next >= 4) --next;
        const int cur_v = cell(x, r, current);
        const int next_v = cell(x, r, next);
        if (cur_v > next_v)
          totals[2 * axis + 0] += next_v - cur_v;
        else if (next_v > cur_v)
          totals[2 * axis + 1] += cur_v - next_v;
        current = next;
        ++next;
      }
    }
  }
  return std::max(totals[0], totals[1]) + std::max(totals[2], totals[3]);
}

double smoothness(Board b) {
  double s = 0;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const int v = cell(b, r, c);
      if (v == 0) continue;
      for (int cc = c + 1; cc < 4; ++cc) {  // nearest tile to the right
        const int w = cell(b, r, cc);
        if (w != 0) {
          s -= std::abs(v - w);
          break;
        }
      }
      for (int rr = r + 1; rr < 4; ++rr) {  // nearest tile below
        const int w = cell(b, rr, c);
        if (w != 0) {
          s -= std::abs(v - w);
          break;
        }
      }
    }
  }
  return s;
}

int free_tiles(Board b) { return count_empty(b); }
int max_value(Board b) { return max_exponent(b); }

double evaluate(Board b, const EvalWeights& w) {
  return w.monotonicity * monotonicity(b) + w.smoothness * smoothness(b) +
         w.free_tiles * std::log(free_tiles(b) + 1.0) + w.max_value * max_value(b);
}

}  // namespace baxter::game
