#include "game/move_tables.h"

#include <memory>

namespace baxter::game {
namespace {

Row reverse_row(Row r) {
  return static_cast<Row>((r >> 12) | ((r >> 4) & 0x00F0) | ((r << 4) & 0x0F00) | (r << 12));
}

std::unique_ptr<MoveTables> build_tables() {
  auto t = std::make_unique<MoveTables>();
  for (uint32_t i = 0; i < 65536; ++i) {
    const Row r = static_cast<Row>(i);
    uint32_t gain = 0;
    t->rows[0][r] = slide_row_left(r, &gain);
    t->score[0][r] = gain;
  }
  for (uint32_t i = 0; i < 65536; ++i) {
    const Row r = static_cast<Row>(i);
    const Row rev = reverse_row(r);
    t->rows[1][r] = reverse_row(t->rows[0][rev]);
    t->score[1][r] = t->score[0][rev];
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

}  // namespace baxter::game
