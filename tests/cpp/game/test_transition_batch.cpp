// TransitionBatch: n games stepped with chosen actions in one call, each exactly a Game(seed), with the
// inputs of the DQN's reward (gain, the heuristics before and after) and the legal moves after.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "game/heuristics.h"
#include "game/move_tables.h"
#include "game/transition_batch.h"

namespace baxter::game {
namespace {

struct Buffers {
  explicit Buffers(int n)
      : bits(n), gain(n), moved(n), legal(4 * n), before(kNumFeatures * n), after(kNumFeatures * n), score(n),
        moves(n) {
    out = {bits.data(), gain.data(), reinterpret_cast<bool*>(moved.data()), reinterpret_cast<bool*>(legal.data()),
           before.data(), after.data(), score.data(), moves.data()};
  }
  std::vector<uint64_t> bits;
  std::vector<int64_t> gain;
  std::vector<char> moved, legal;
  std::vector<double> before, after;
  std::vector<int64_t> score, moves;
  TransitionOut out;
};

std::vector<double> features_of(Board b) {
  return {monotonicity(b), smoothness(b), static_cast<double>(free_tiles(b)), static_cast<double>(max_value(b))};
}

// The first legal move of a board, cycling the preferred one so that the games differ.
int64_t some_legal_move(Board b, int turn) {
  const int mask = legal_mask(b);
  for (int k = 0; k < kNumActions; ++k) {
    const int a = (turn + k) % kNumActions;
    if ((mask >> a) & 1) return a;
  }
  return -1;
}

TEST(TransitionBatch, EachGameIsTheSingleGameOfItsSeedStepForStep) {
  const int n = 3;
  const std::vector<uint64_t> seeds = {7, 1ULL << 40, 123456789};
  TransitionBatch batch(n);
  std::vector<Game> single;
  for (int i = 0; i < n; ++i) {
    batch.start(i, seeds[i]);
    single.emplace_back(seeds[i]);
  }
  Buffers buf(n);
  int steps_checked = 0;
  for (int turn = 0; turn < 400; ++turn) {
    std::vector<int64_t> actions(n);
    for (int i = 0; i < n; ++i) actions[i] = some_legal_move(single[i].board(), turn + i);
    bool any = false;
    for (int64_t a : actions) any = any || a >= 0;
    if (!any) break;
    std::vector<Board> before(n);
    for (int i = 0; i < n; ++i) before[i] = single[i].board();
    batch.step(actions.data(), buf.out);
    for (int i = 0; i < n; ++i) {
      uint32_t gain = 0;
      const bool moved = actions[i] >= 0 && single[i].step(static_cast<int>(actions[i]), &gain);
      ASSERT_EQ(buf.bits[i], single[i].board()) << "game " << i << " turn " << turn;
      EXPECT_EQ(static_cast<bool>(buf.moved[i]), moved);
      EXPECT_EQ(buf.gain[i], static_cast<int64_t>(gain));
      EXPECT_EQ(buf.score[i], static_cast<int64_t>(single[i].score()));
      EXPECT_EQ(buf.moves[i], single[i].moves());
      for (int a = 0; a < 4; ++a) EXPECT_EQ(static_cast<bool>(buf.legal[4 * i + a]), (single[i].legal() >> a) & 1);
      const std::vector<double> fb = features_of(before[i]), fa = features_of(single[i].board());
      for (int k = 0; k < kNumFeatures; ++k) {
        EXPECT_EQ(buf.before[kNumFeatures * i + k], fb[k]);
        EXPECT_EQ(buf.after[kNumFeatures * i + k], fa[k]);
      }
      EXPECT_EQ(batch.game(i).board(), single[i].board());
    }
    ++steps_checked;
  }
  EXPECT_GT(steps_checked, 100);
}

TEST(TransitionBatch, AGameThatSitsTheStepOutIsUnchangedAndDescribed) {
  TransitionBatch batch(2);
  batch.start(0, 5);
  batch.start(1, 6);
  const Game g1 = batch.game(1);
  Buffers buf(2);
  const std::vector<int64_t> actions = {some_legal_move(batch.game(0).board(), 0), -1};
  batch.step(actions.data(), buf.out);
  EXPECT_TRUE(buf.moved[0]);
  EXPECT_FALSE(buf.moved[1]);
  EXPECT_EQ(buf.gain[1], 0);
  EXPECT_EQ(buf.bits[1], g1.board());
  EXPECT_EQ(batch.game(1).board(), g1.board());
  EXPECT_EQ(batch.game(1).moves(), 0);
  EXPECT_EQ(batch.game(1).rng().state(), g1.rng().state());
  EXPECT_EQ(buf.before[kNumFeatures + 2], buf.after[kNumFeatures + 2]);
}

TEST(TransitionBatch, AnActionOutOfRangeIsRefusedNamingTheGameBeforeAnyGameMoves) {
  TransitionBatch batch(3);
  for (int i = 0; i < 3; ++i) batch.start(i, 10 + i);
  std::vector<Board> boards;
  for (int i = 0; i < 3; ++i) boards.push_back(batch.game(i).board());
  Buffers buf(3);
  const std::vector<int64_t> actions = {0, 1, 4};
  try {
    batch.step(actions.data(), buf.out);
    FAIL() << "an action of 4 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("game 2's action 4"), std::string::npos) << e.what();
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(batch.game(i).board(), boards[i]);
}

TEST(TransitionBatch, ASetGameContinuesAsTheGameItCopies) {
  Game original(99);
  for (int t = 0; t < 30; ++t) original.step(static_cast<int>(some_legal_move(original.board(), t)));
  TransitionBatch batch(1);
  batch.set_game(0, original);
  Buffers buf(1);
  for (int t = 0; t < 30; ++t) {
    const int64_t a = some_legal_move(original.board(), 3 * t);
    if (a < 0) break;
    batch.step(&a, buf.out);
    original.step(static_cast<int>(a));
    ASSERT_EQ(buf.bits[0], original.board()) << "move " << t;
  }
}

TEST(TransitionBatch, ABadSizeOrGameIndexIsRefused) {
  EXPECT_THROW(TransitionBatch(0), std::invalid_argument);
  TransitionBatch batch(2);
  EXPECT_THROW(batch.start(2, 1), std::out_of_range);
  EXPECT_THROW(batch.game(-1), std::out_of_range);
}

}  // namespace
}  // namespace baxter::game
