#include <gtest/gtest.h>

#include "game/expectimax.h"
#include "game/heuristics.h"
#include "game/move_tables.h"
#include "game/play.h"

using namespace baxter::game;

namespace {
Board from_rows(std::initializer_list<std::initializer_list<int>> rows) {
  Board b = 0;
  int r = 0;
  for (auto row : rows) {
    int c = 0;
    for (int e : row) b |= Board(e) << (4 * (4 * r + c++));
    ++r;
  }
  return b;
}
}  // namespace

TEST(Heuristics, PaperFeaturesOnKnownBoards) {
  const Board sorted = from_rows({{4, 3, 2, 1}, {3, 2, 1, 0}, {2, 1, 0, 0}, {1, 0, 0, 0}});
  EXPECT_DOUBLE_EQ(monotonicity(sorted), 0.0);
  const Board zigzag = from_rows({{1, 5, 1, 5}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}});
  EXPECT_LT(monotonicity(zigzag), -3.0);
  EXPECT_EQ(free_tiles(sorted), 6);
  EXPECT_EQ(max_value(sorted), 4);
  const Board flat = from_rows({{3, 3, 0, 0}, {3, 3, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}});
  EXPECT_DOUBLE_EQ(smoothness(flat), 0.0);
  EXPECT_DOUBLE_EQ(smoothness(from_rows({{1, 0, 0, 4}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}})), -3.0);
  EXPECT_GT(evaluate(sorted), evaluate(zigzag));
}

TEST(Expectimax, TakesTheObviousMergeAndAvoidsLosing) {
  Expectimax search;
  // Moving right or left merges the two 1024s into 2048; up/down do not move anything useful.
  const Board b = from_rows({{10, 10, 0, 0}, {1, 2, 3, 4}, {4, 3, 2, 1}, {1, 2, 3, 4}});
  const ExpectimaxResult r = search.search(b);
  ASSERT_GE(r.action, 0);
  EXPECT_TRUE(r.action == kLeft || r.action == kRight) << r.action;
  EXPECT_GT(r.nodes, 0u);
  Board lost = 0;
  for (int i = 0; i < 16; ++i) lost |= Board((i / 4 + i % 4) % 2 + 1) << (4 * i);
  EXPECT_EQ(search.search(lost).action, -1);
}

TEST(Expectimax, PlaysFarBetterThanRandom) {
  ExpectimaxSettings s;
  s.max_depth = 2;  // shallow: this is a behaviour test, not the figure
  int reached_512 = 0;
  for (uint64_t seed = 0; seed < 3; ++seed) reached_512 += play_expectimax_game(seed, s, 600).max_exponent >= 9;
  int random_512 = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) random_512 += play_random_game(seed).max_exponent >= 9;
  EXPECT_EQ(reached_512, 3);
  EXPECT_EQ(random_512, 0);
}

TEST(Play, RandomGamesAreReproducibleAndRecordFirstReach) {
  const GameRecord a = play_random_game(11), b = play_random_game(11);
  EXPECT_EQ(a.moves, b.moves);
  EXPECT_EQ(a.score, b.score);
  EXPECT_GT(a.moves, 20);
  EXPECT_EQ(a.first_reach[1], 0);
  for (int e = 2; e <= a.max_exponent; ++e) EXPECT_GE(a.first_reach[e], a.first_reach[e - 1]);
  EXPECT_EQ(a.first_reach[a.max_exponent + 1], -1);
}
