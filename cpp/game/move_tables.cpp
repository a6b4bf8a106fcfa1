#include "game/move_tables.h"

#include <memory>

namespace baxter::game {
namespace {

Row reverse_row(Row r) {
  return static_cast<Row>((r >> 12) | ((r >> 4) & 0x00F0) | ((r << 4) & 0x0F00) | (r << 12));
}

// A row's four nibbles spread down one column: nibble k goes to cell (k, 0).
Board unpack_col(Row r) {
  const Board x = r;
  return (x | (x << 12) | (x << 24) | (x << 36)) & 0x000F000F000F000FULL;
}

std::unique_ptr<MoveTables> build_tables() {
  auto t = std::make_unique<MoveTables>();
  for (uint32_t i = 0; i < 65536; ++i) {
    const Row r = static_cast<Row>(i);
    uint32_t gain = 0;
    const Row l = slide_row_left(r, &gain);
    t->left[r] = l;
    t->left_score[r] = gain;
  }
  for (uint32_t i = 0; i < 65536; ++i) {
    const Row r = static_cast<Row>(i);
    const Row rev = reverse_row(r);
    t->right[r] = reverse_row(t->left[rev]);
    t->right_score[r] = t->left_score[rev];
    t->up_col[r] = unpack_col(t->left[r]) ^ unpack_col(r);
    t->down_col[r] = unpack_col(t->right[r]) ^ unpack_col(r);
  }
  return t;
}

}  // namespace

Row slide_row_left(Row r, uint32_t* gain) {
  int line[4];
  for (int c = 0; c < 4; ++c) line[c] = (r >> (4 * c)) & 0xF;
  int out[4] = {0, 0, 0, 0};
  int n = 0;
  bool last_merged = true;  // nothing to merge with yet
  for (int c = 0; c < 4; ++c) {
    const int e = line[c];
    if (e == 0) continue;
    // Two 32768 tiles would make 65536, which a nibble cannot hold: they stay apart (documented limit).
    if (!last_merged && out[n - 1] == e && e < kMaxExponent) {
      out[n - 1] = e + 1;
      if (gain) *gain += 1u << (e + 1);
      last_merged = true;
    } else {
      out[n++] = e;
      last_merged = false;
    }
  }
  Row result = 0;
  for (int c = 0; c < 4; ++c) result |= static_cast<Row>(out[c] << (4 * c));
  return result;
}

const MoveTables& move_tables() {
  static const std::unique_ptr<MoveTables> tables = build_tables();
  return *tables;
}

Board slide(Board b, int action) {
  const MoveTables& t = move_tables();
  switch (action) {
    case kLeft:
      return Board(t.left[row(b, 0)]) | (Board(t.left[row(b, 1)]) << 16) |
             (Board(t.left[row(b, 2)]) << 32) | (Board(t.left[row(b, 3)]) << 48);
    case kRight:
      return Board(t.right[row(b, 0)]) | (Board(t.right[row(b, 1)]) << 16) |
             (Board(t.right[row(b, 2)]) << 32) | (Board(t.right[row(b, 3)]) << 48);
    case kUp: {
      const Board tr = transpose(b);
      return b ^ t.up_col[row(tr, 0)] ^ (t.up_col[row(tr, 1)] << 4) ^ (t.up_col[row(tr, 2)] << 8) ^
             (t.up_col[row(tr, 3)] << 12);
    }
    case kDown: {
      const Board tr = transpose(b);
      return b ^ t.down_col[row(tr, 0)] ^ (t.down_col[row(tr, 1)] << 4) ^
             (t.down_col[row(tr, 2)] << 8) ^ (t.down_col[row(tr, 3)] << 12);
    }
    default:
      return b;
  }
}

Board slide(Board b, int action, uint32_t* gain) {
  const MoveTables& t = move_tables();
  uint32_t g = 0;
  if (action == kLeft || action == kRight) {
    const uint32_t* score = action == kLeft ? t.left_score : t.right_score;
    for (int r = 0; r < 4; ++r) g += score[row(b, r)];
  } else if (action == kUp || action == kDown) {
    const uint32_t* score = action == kUp ? t.left_score : t.right_score;
    const Board tr = transpose(b);
    for (int r = 0; r < 4; ++r) g += score[row(tr, r)];
  }
  *gain += g;
  return slide(b, action);
}

int legal_mask(Board b) {
  int mask = 0;
  for (int a = 0; a < kNumActions; ++a) mask |= (slide(b, a) != b) << a;
  return mask;
}

}  // namespace baxter::game
