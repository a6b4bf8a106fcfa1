#include <gtest/gtest.h>

#include <random>

#include "game/game.h"
#include "game/move_tables.h"
#include "game/values.h"

using namespace baxter::game;

namespace {
Board random_board(std::mt19937_64& rng) {
  Board b = 0;
  for (int i = 0; i < 16; ++i) {
    const int e = static_cast<int>(rng() % 12);  // 0 (empty) .. 2048
    b |= Board(e) << (4 * i);
  }
  return b;
}
}  // namespace

TEST(MoveTables, LegalMaskIsEveryMoveThatChangesTheBoard) {
  std::mt19937_64 rng(11);
  int masks_seen = 0;
  for (int n = 0; n < 20000; ++n) {
    Board b = random_board(rng);
    if (n % 4 == 0) b &= rng();  // sparser boards too
    if (n % 4 == 1) b = rng();   // every exponent up to 15
    int expected = 0;
    for (int a = 0; a < 4; ++a) expected |= (slide(b, a) != b) << a;
    ASSERT_EQ(legal_mask(b), expected) << std::hex << b;
    masks_seen |= 1 << expected;
  }
  EXPECT_GT(__builtin_popcount(masks_seen), 8);  // the boards exercised many different masks
}

TEST(MoveTables, RowRulesOfTheOriginal) {
  auto row = [](int a, int b, int c, int d) { return static_cast<Row>(a | b << 4 | c << 8 | d << 12); };
  uint32_t gain = 0;
  EXPECT_EQ(slide_row_left(row(1, 1, 1, 1), &gain), row(2, 2, 0, 0));  // [2,2,2,2] -> [4,4,0,0]
  EXPECT_EQ(gain, 8u);
  gain = 0;
  EXPECT_EQ(slide_row_left(row(1, 1, 1, 0), &gain), row(2, 1, 0, 0));  // [2,2,2,0] -> [4,2,0,0]
  EXPECT_EQ(slide_row_left(row(2, 1, 1, 0), &gain), row(2, 2, 0, 0));  // [4,2,2,0] -> [4,4] no chain
  EXPECT_EQ(slide_row_left(row(2, 2, 3, 0), &gain), row(3, 3, 0, 0));  // [4,4,8,0] -> [8,8]
  EXPECT_EQ(slide_row_left(row(0, 0, 0, 5), &gain), row(5, 0, 0, 0));
}

TEST(MoveTables, TableSlideMatchesValueSlideOnRandomBoards) {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 20000; ++n) {
    const Board b = random_board(rng);
    for (int a = 0; a < 4; ++a) {
      uint32_t gain = 0;
      const Board fast = slide(b, a, &gain);
      Values out{};
      const int64_t g = slide_values(to_values(b), a, &out);
      ASSERT_EQ(to_values(fast), out) << "board " << std::hex << b << " action " << a;
      ASSERT_EQ(static_cast<int64_t>(gain), g);
    }
  }
}

TEST(MoveTables, TransposeIsAnInvolutionThatSwapsCells) {
  std::mt19937_64 rng(3);
  for (int n = 0; n < 1000; ++n) {
    const Board b = random_board(rng);
    const Board t = transpose(b);
    EXPECT_EQ(transpose(t), b);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) EXPECT_EQ(cell(t, r, c), cell(b, c, r));
  }
}

TEST(MoveTables, CountEmptyAndLegalMask) {
  EXPECT_EQ(count_empty(0), 16);
  EXPECT_EQ(count_empty(0x1111111111111111ULL), 0);
  // A full checkerboard of 2s and 4s has no legal move.
  Board chess = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) chess |= Board((r + c) % 2 + 1) << (4 * (4 * r + c));
  EXPECT_EQ(legal_mask(chess), 0);
  EXPECT_TRUE(is_over(chess));
  // One tile in the top-left corner can go right or down only.
  EXPECT_EQ(legal_mask(Board{1}), (1 << kRight) | (1 << kDown));
}

TEST(MoveTables, TwoLargestTilesDoNotOverflowTheNibble) {
  const Board b = Board(15) | Board(15) << 4;  // [32768, 32768, 0, 0]
  uint32_t gain = 0;
  EXPECT_EQ(slide(b, kLeft, &gain), b);
  EXPECT_EQ(gain, 0u);
}

TEST(Game, SameSeedSameGameAndSpawnDistribution) {
  Game a(42), b(42), c(43);
  EXPECT_EQ(a.board(), b.board());
  EXPECT_EQ(count_empty(a.board()), 14);
  int fours = 0, spawns = 0;
  Xoshiro256 rng(5);
  for (int i = 0; i < 100000; ++i) {
    const Board s = spawn_tile(0, rng);
    fours += max_exponent(s) == 2;
    ++spawns;
  }
  EXPECT_NEAR(fours / static_cast<double>(spawns), 0.1, 0.005);
  for (int i = 0; i < 50; ++i) {
    const int mask = a.legal();
    if (!mask) break;
    const int act = __builtin_ctz(mask);
    EXPECT_EQ(a.step(act), b.step(act));
    EXPECT_EQ(a.board(), b.board());
  }
  EXPECT_NE(Game(42).board(), c.board());  // seeds 42 and 43 happen to start differently
}

TEST(Game, IllegalMoveIsANoOp) {
  Game g = Game::from_board(Board{1}, 0);  // a 2 in the top-left corner
  uint32_t gain = 9;
  EXPECT_FALSE(g.step(kUp, &gain));
  EXPECT_EQ(gain, 0u);
  EXPECT_EQ(g.board(), Board{1});
  EXPECT_EQ(g.moves(), 0);
  EXPECT_TRUE(g.step(kDown));
  EXPECT_EQ(count_empty(g.board()), 14);
}

TEST(Values, ErrorsNameTheCell) {
  Values v{};
  v[5] = 3;
  try {
    to_board(v);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("row 1, column 1"), std::string::npos) << e.what();
  }
  v[5] = 65536;
  EXPECT_THROW(to_board(v), std::invalid_argument);
  Values out{};
  EXPECT_EQ(slide_values(v, kLeft, &out), 0);  // the value slide holds 65536
  EXPECT_EQ(out[4], 65536);
}

TEST(Game, SpawnIsUniformOverEmptyCells) {
  Xoshiro256 rng(9);
  // Three empty cells at indices 2, 7 and 13; every other cell holds a 2.
  Board b = 0;
  for (int i = 0; i < 16; ++i)
    if (i != 2 && i != 7 && i != 13) b |= Board{1} << (4 * i);
  int hits[16] = {0};
  const int n = 300000;
  for (int k = 0; k < n; ++k) {
    const Board s = spawn_tile(b, rng) ^ b;
    ASSERT_EQ(__builtin_popcountll(s) >= 1, true);
    hits[__builtin_ctzll(s) / 4]++;
  }
  for (int i : {2, 7, 13}) EXPECT_NEAR(hits[i] / double(n), 1.0 / 3, 0.005) << i;
  EXPECT_EQ(hits[2] + hits[7] + hits[13], n);
}
