#include "game/transition_batch.h"

#include <stdexcept>
#include <string>

#include "game/heuristics.h"

namespace baxter::game {
namespace {

void write_features(Board b, double* f) {
  f[0] = monotonicity(b);
  f[1] = smoothness(b);
  f[2] = free_tiles(b);
  f[3] = max_value(b);
}

}  // namespace

TransitionBatch::TransitionBatch(int n) : games_(n < 0 ? 0 : static_cast<size_t>(n)) {
  if (n <= 0) {
    throw std::invalid_argument("TransitionBatch: the number of games must be positive, got " + std::to_string(n));
  }
}

const Game& TransitionBatch::game(int i) const {
  if (i < 0 || i >= size()) {
    throw std::out_of_range("TransitionBatch: game " + std::to_string(i) + " out of range 0.." +
                            std::to_string(size() - 1));
  }
  return games_[i];
}

void TransitionBatch::start(int i, uint64_t seed) {
  game(i);  // range check
  games_[i] = Game(seed);
}

void TransitionBatch::set_game(int i, const Game& g) {
  game(i);
  games_[i] = g;
}

void TransitionBatch::step(const int64_t* actions, const TransitionOut& out) {
  const int n = size();
  for (int i = 0; i < n; ++i) {
    if (actions[i] < -1 || actions[i] >= kNumActions) {
      throw std::invalid_argument("TransitionBatch.step: game " + std::to_string(i) + "'s action " +
                                  std::to_string(actions[i]) +
                                  " is not 0..3 (0 up, 1 right, 2 down, 3 left) or -1 (sit the step out)");
    }
  }
  for (int i = 0; i < n; ++i) {
    Game& g = games_[i];
    const size_t row = static_cast<size_t>(i);
    write_features(g.board(), out.features_before + kNumFeatures * row);
    uint32_t gain = 0;
    out.moved[i] = actions[i] >= 0 && g.step(static_cast<int>(actions[i]), &gain);
    const Board b = g.board();
    out.bits[i] = b;
    out.gain[i] = gain;
    const int mask = g.legal();
    for (int a = 0; a < kNumActions; ++a) out.legal[4 * row + a] = (mask >> a) & 1;
    write_features(b, out.features_after + kNumFeatures * row);
    out.score[i] = static_cast<int64_t>(g.score());
    out.moves[i] = g.moves();
  }
}

}  // namespace baxter::game
