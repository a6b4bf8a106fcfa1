#include "game/values.h"

#include <algorithm>
#include <stdexcept>

namespace baxter::game {

void check_values(const Values& v, int64_t max_value) {
  for (int i = 0; i < 16; ++i) {
    const int64_t x = v[i];
    const std::string where = "cell (row " + std::to_string(i / 4) + ", column " + std::to_string(i % 4) + ")";
    if (x < 0) throw std::invalid_argument("negative tile " + std::to_string(x) + " at " + where);
    if (x == 0) continue;
    if (x == 1 || (x & (x - 1)) != 0)
      throw std::invalid_argument("tile " + std::to_string(x) + " at " + where + " is not a power of two >= 2");
    if (x > max_value)
      throw std::invalid_argument("tile " + std::to_string(x) + " at " + where + " exceeds the largest tile " +
                                  std::to_string(max_value) + " this function accepts");
  }
}

Board to_board(const Values& v) {
  check_values(v, int64_t{1} << kMaxExponent);
  Board b = 0;
  for (int i = 0; i < 16; ++i) {
    if (v[i] != 0) b |= Board(__builtin_ctzll(static_cast<uint64_t>(v[i]))) << (4 * i);
  }
  return b;
}

Values to_values(Board b) {
  Values v{};
  for (int i = 0; i < 16; ++i) {
    const int e = cell(b, i);
    v[i] = e == 0 ? 0 : int64_t{1} << e;
  }
  return v;
}

int64_t slide_values(const Values& in, int action, Values* out) {
  to_direction(action);  // throws std::invalid_argument outside 0..3
  check_values(in, int64_t{1} << 62);
  // Each line is read from the wall the tiles move toward.
  int64_t gain = 0;
  *out = Values{};
  for (int line = 0; line < 4; ++line) {
    int idx[4];
    for (int k = 0; k < 4; ++k) {
      switch (action) {
        case kUp: idx[k] = 4 * k + line; break;
        case kDown: idx[k] = 4 * (3 - k) + line; break;
        case kLeft: idx[k] = 4 * line + k; break;
        default: idx[k] = 4 * line + (3 - k); break;
      }
    }
    int64_t res[4] = {0, 0, 0, 0};
    int n = 0;
    bool last_merged = true;
    for (int k = 0; k < 4; ++k) {
      const int64_t x = in[idx[k]];
      if (x == 0) continue;
      if (!last_merged && res[n - 1] == x) {
        res[n - 1] = 2 * x;
        gain += 2 * x;
        last_merged = true;
      } else {
        res[n++] = x;
        last_merged = false;
      }
    }
    for (int k = 0; k < 4; ++k) (*out)[idx[k]] = res[k];
  }
  return gain;
}

}  // namespace baxter::game
