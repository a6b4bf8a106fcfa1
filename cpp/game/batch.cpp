#include "game/batch.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace baxter::game {
namespace {

// The bytes of a 32-bit word spread to every other byte of a 64-bit one: 0xDDCCBBAA -> 0x00DD00CC00BB00AA.
inline uint64_t spread_bytes(uint64_t x) {
  x = (x | (x << 16)) & 0x0000FFFF0000FFFFULL;
  return (x | (x << 8)) & 0x00FF00FF00FF00FFULL;
}

// The 16 cells' exponents, one byte each in cell order: the even cells' nibbles and the odd cells'
// nibbles interleaved (the per-step output, so without a loop over cells).
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "write_exponents stores cell 0 in the lowest byte");
inline void write_exponents(Board b, uint8_t* out) {
  const uint64_t even = b & 0x0F0F0F0F0F0F0F0FULL, odd = (b >> 4) & 0x0F0F0F0F0F0F0F0FULL;
  const uint64_t lo = spread_bytes(even & 0xFFFFFFFFULL) | spread_bytes(odd & 0xFFFFFFFFULL) << 8;
  const uint64_t hi = spread_bytes(even >> 32) | spread_bytes(odd >> 32) << 8;
  std::memcpy(out, &lo, 8);  // little-endian byte order: cell 0 first
  std::memcpy(out + 8, &hi, 8);
}

}  // namespace

GameBatch::GameBatch(int n, int max_steps)
    : games_(n < 0 ? 0 : static_cast<size_t>(n)), steps_(games_.size(), 0), ended_(games_.size(), 1),
      max_steps_(max_steps) {
  if (n <= 0) throw std::invalid_argument("GameBatch: the number of games must be positive, got " + std::to_string(n));
}

const Game& GameBatch::game(int i) const {
  if (i < 0 || i >= size()) {
    throw std::out_of_range("GameBatch: game " + std::to_string(i) + " out of range 0.." + std::to_string(size() - 1));
  }
  return games_[i];
}

void GameBatch::write(int i, uint32_t gain, bool moved, bool started, const BatchOut& out) {
  const Game& g = games_[i];
  const Board b = g.board();
  uint8_t* e = out.exponents + 16 * static_cast<size_t>(i);
  write_exponents(b, e);
  uint8_t top = 0;
  for (int c = 0; c < 16; ++c) top = e[c] > top ? e[c] : top;
  const int mask = g.legal();
  int8_t* m = out.action_mask + 4 * static_cast<size_t>(i);
  for (int a = 0; a < 4; ++a) m[a] = static_cast<int8_t>((mask >> a) & 1);
  const bool terminated = !started && mask == 0;
  const bool truncated = !started && !terminated && max_steps_ >= 0 && steps_[i] >= max_steps_;
  ended_[i] = terminated || truncated;
  out.reward[i] = static_cast<double>(gain);
  out.terminated[i] = terminated;
  out.truncated[i] = truncated;
  out.score[i] = static_cast<int64_t>(g.score());
  out.moves[i] = g.moves();
  out.max_tile[i] = top ? int64_t{1} << top : 0;
  out.moved[i] = moved;
  out.started[i] = started;
}

void GameBatch::reset(int i, uint64_t seed, const BatchOut& out) {
  game(i);  // range check
  games_[i] = Game(seed);
  steps_[i] = 0;
  write(i, 0, true, true, out);
}

void GameBatch::step(const int64_t* actions, const uint64_t* seeds, const BatchOut& out) {
  const int n = size();
  for (int i = 0; i < n; ++i) {
    if (actions[i] < 0 || actions[i] >= kNumActions) {
      throw std::invalid_argument("GameBatch.step: game " + std::to_string(i) + "'s action " +
                                  std::to_string(actions[i]) + " is not 0..3 (0 up, 1 right, 2 down, 3 left)");
    }
  }
  for (int i = 0; i < n; ++i) {
    if (ended_[i]) {
      games_[i] = Game(seeds[i]);
      steps_[i] = 0;
      write(i, 0, true, true, out);
      continue;
    }
    uint32_t gain = 0;
    const bool moved = games_[i].step(static_cast<int>(actions[i]), &gain);
    ++steps_[i];
    write(i, gain, moved, false, out);
  }
}

}  // namespace baxter::game
