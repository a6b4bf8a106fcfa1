#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "game/expectimax.h"
#include "game/game.h"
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
  s.extend_nodes = 0;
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

namespace {

// A plain recursive expectimax with no transposition table, written from the definition: max over
// the legal moves, expectation over every empty cell x {2: 0.9, 4: 0.1}, depth counted in chance
// layers below the scored move, branches below the probability cut-off scored statically.
struct ReferenceExpectimax {
  int limit;
  double cutoff;
  double chance(Board b, double prob, int depth) const {
    if (prob < cutoff || depth >= limit) return expectimax_eval(b);
    const int empty = count_empty(b);
    const double p = prob / empty;
    double total = 0;
    for (int i = 0; i < 16; ++i) {
      if (cell(b, i) != 0) continue;
      total += 0.9 * best_move(set_cell(b, i, 1), p * 0.9, depth);
      total += 0.1 * best_move(set_cell(b, i, 2), p * 0.1, depth);
    }
    return total / empty;
  }
  double best_move(Board b, double prob, int depth) const {
    double best = 0;
    for (int a = 0; a < kNumActions; ++a) {
      const Board nb = slide(b, a);
      if (nb != b) best = std::max(best, chance(nb, prob, depth + 1));
    }
    return best;
  }
  double value(Board b, int action) const {
    const Board nb = slide(b, action);
    return nb == b ? 0.0 : chance(nb, 1.0, 0);
  }
};

// Boards from the first moves of a real (shallow-search) game: varied, mid-game, cheap to search.
std::vector<Board> game_boards(uint64_t seed, int moves, int stride) {
  ExpectimaxSettings s;
  s.max_depth = 1;
  s.extend_nodes = 0;
  Expectimax quick(s);
  Game g(seed);
  std::vector<Board> out;
  for (int m = 0; m < moves; ++m) {
    if (m % stride == 0) out.push_back(g.board());
    const ExpectimaxResult r = quick.search(g.board());
    if (r.action < 0) break;
    g.step(r.action);
  }
  return out;
}

}  // namespace

// Without the table the search must be exactly the textbook recursion: depth counting, the cut-off
// and the chance weights all show up in the value.
TEST(Expectimax, WithoutTableEqualsPlainRecursion) {
  ExpectimaxSettings s;
  s.min_depth = s.max_depth = 3;
  s.cache_depth = 0;
  s.extend_nodes = 0;
  Expectimax search(s);
  const ReferenceExpectimax ref{3, s.prob_cutoff};
  // Early boards are open: there the cut-off decides much of the tree.
  for (Board b : game_boards(5, 400, 25)) {
    const ExpectimaxResult r = search.search(b);
    EXPECT_EQ(r.depth, 3);
    for (int a = 0; a < kNumActions; ++a)
      EXPECT_NEAR(r.values[a], ref.value(b, a), 1e-9 * ref.value(b, 0) + 1e-9) << std::hex << b << " action " << a;
  }
}

// The table (shared by the four top-level moves, 32-bit values) reuses a board's value only where
// it was searched at least as deep below; that may change values marginally and decisions rarely.
TEST(Expectimax, TableKeepsTheDecisionsOfPlainRecursion) {
  ExpectimaxSettings s;
  s.min_depth = s.max_depth = 3;
  s.extend_nodes = 0;
  Expectimax search(s);
  const ReferenceExpectimax ref{3, s.prob_cutoff};
  int boards = 0, agree = 0, values = 0;
  double rel_diff = 0;
  for (Board b : game_boards(6, 900, 15)) {
    const ExpectimaxResult r = search.search(b);
    if (r.action < 0) continue;
    double best = 0;
    int best_action = -1;
    for (int a = 0; a < kNumActions; ++a) {
      const double v = ref.value(b, a);
      if (v > 0) rel_diff += std::abs(r.values[a] - v) / v, ++values;
      if (v > best) best = v, best_action = a;
    }
    ++boards;
    agree += r.action == best_action;
  }
  ASSERT_GE(boards, 50);
  EXPECT_GE(agree, boards * 95 / 100) << agree << " of " << boards;
  // Measured 3.6e-5; reusing values searched less deep (the wrong direction of the depth test) gives 1.7e-4.
  EXPECT_LT(rel_diff / values, 1e-4) << "mean relative value difference";
}

TEST(Expectimax, DepthFollowsDistinctTilesCappedByMaxDepth) {
  ExpectimaxSettings s;  // min 3, max 4
  s.extend_nodes = 0;
  Expectimax search(s);
  // 2 distinct tiles: the minimum depth.
  EXPECT_EQ(search.search(from_rows({{1, 2, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}})).depth, 3);
  // 9 distinct tiles ask for 7 and get the cap.
  const Board many = from_rows({{9, 8, 7, 6}, {1, 2, 3, 4}, {5, 0, 0, 0}, {0, 0, 0, 0}});
  EXPECT_EQ(search.search(many).depth, 4);
}

// A crowded board is cheap to search, so the search goes deeper there (toward distinct - 2) - and
// the result, nodes included, accounts for every depth searched.
TEST(Expectimax, CheapCrowdedBoardsAreSearchedDeeper) {
  const Board crowded = from_rows({{11, 10, 9, 8}, {4, 5, 6, 7}, {3, 2, 1, 2}, {1, 0, 0, 3}});
  ExpectimaxSettings capped;
  capped.extend_nodes = 0;
  ExpectimaxSettings extended;  // the defaults: the "fast" preset
  ASSERT_GT(extended.extend_nodes, 0u);
  const ExpectimaxResult a = Expectimax(capped).search(crowded);
  const ExpectimaxResult b = Expectimax(extended).search(crowded);
  EXPECT_EQ(a.depth, 4);
  EXPECT_GT(b.depth, 4);
  EXPECT_LE(b.depth, extended.extend_max_depth);
  EXPECT_GT(b.nodes, a.nodes);
  // The same depth asked for directly gives the same values: deepening is only a choice of depth.
  ExpectimaxSettings direct;
  direct.min_depth = direct.max_depth = b.depth;
  direct.extend_nodes = 0;
  const ExpectimaxResult c = Expectimax(direct).search(crowded);
  EXPECT_EQ(c.action, b.action);
  for (int k = 0; k < kNumActions; ++k) EXPECT_NEAR(c.values[k], b.values[k], 1e-6 * c.values[k]);
  // An open board with few distinct tiles asks for no more than the minimum: nothing to extend.
  const Board open = from_rows({{1, 2, 0, 0}, {0, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0, 0}});
  EXPECT_EQ(Expectimax(extended).search(open).depth, 3);
}
