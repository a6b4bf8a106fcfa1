// GameBatch: n games in one call, each exactly a Game(seed), restarted on the step after it ends.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "game/batch.h"

namespace baxter::game {
namespace {

struct Buffers {
  explicit Buffers(int n)
      : exponents(16 * n), reward(n), terminated(n), truncated(n), mask(4 * n), score(n), moves(n), max_tile(n),
        moved(n), started(n) {
    out = {exponents.data(), reward.data(), reinterpret_cast<bool*>(terminated.data()),
           reinterpret_cast<bool*>(truncated.data()), mask.data(), score.data(), moves.data(), max_tile.data(),
           reinterpret_cast<bool*>(moved.data()), reinterpret_cast<bool*>(started.data())};
  }
  std::vector<uint8_t> exponents;
  std::vector<double> reward;
  std::vector<char> terminated, truncated;
  std::vector<int8_t> mask;
  std::vector<int64_t> score, moves, max_tile;
  std::vector<char> moved, started;
  BatchOut out;
};

Board board_of(const Buffers& b, int i) {
  Board x = 0;
  for (int c = 0; c < 16; ++c) x = set_cell(x, c, b.exponents[16 * i + c]);
  return x;
}

TEST(GameBatch, EachGameIsTheSingleGameOfItsSeedAndRestartsOnTheStepAfterItEnds) {
  const int n = 3;
  GameBatch batch(n);
  Buffers buf(n);
  std::vector<uint64_t> seeds = {11, 12, 13};
  for (int i = 0; i < n; ++i) batch.reset(i, seeds[i], buf.out);
  std::vector<Game> ref = {Game(11), Game(12), Game(13)};
  std::vector<bool> ended(n, false);
  int restarts = 0;
  Xoshiro256 rng(5);
  for (int t = 0; t < 3000; ++t) {
    std::vector<int64_t> actions(n);
    for (auto& a : actions) a = rng.below(4);
    std::vector<uint64_t> next = {100u + t, 200u + t, 300u + t};
    batch.step(actions.data(), next.data(), buf.out);
    for (int i = 0; i < n; ++i) {
      uint32_t gain = 0;
      bool moved = true;
      if (ended[i]) {
        ref[i] = Game(next[i]);
        ++restarts;
      } else {
        moved = ref[i].step(static_cast<int>(actions[i]), &gain);
      }
      ASSERT_EQ(buf.started[i] != 0, ended[i]) << "game " << i << " step " << t;
      ASSERT_EQ(board_of(buf, i), ref[i].board());
      ASSERT_EQ(buf.reward[i], ended[i] ? 0.0 : static_cast<double>(gain));
      ASSERT_EQ(buf.moved[i] != 0, moved);
      ASSERT_EQ(buf.score[i], static_cast<int64_t>(ref[i].score()));
      ASSERT_EQ(buf.moves[i], ref[i].moves());
      for (int a = 0; a < 4; ++a) ASSERT_EQ(buf.mask[4 * i + a], (ref[i].legal() >> a) & 1);
      ASSERT_EQ(buf.terminated[i] != 0, !ended[i] && ref[i].over());
      ASSERT_FALSE(buf.truncated[i]);
      ended[i] = buf.terminated[i];
    }
  }
  EXPECT_GT(restarts, 10);  // random play ends a game every ~120 moves
}

TEST(GameBatch, TruncatesAfterMaxStepsCountingNoOps) {
  GameBatch batch(1, 5);
  Buffers buf(1);
  batch.reset(0, 7, buf.out);
  const uint64_t seed = 8;
  for (int t = 1; t <= 5; ++t) {
    const int64_t up = kUp;  // repeated: mostly no-ops after the first, which still count
    batch.step(&up, &seed, buf.out);
    EXPECT_EQ(buf.truncated[0] != 0, t == 5) << t;
  }
  const int64_t up = kUp;
  batch.step(&up, &seed, buf.out);
  EXPECT_TRUE(buf.started[0]);
  EXPECT_EQ(board_of(buf, 0), Game(8).board());
}

TEST(GameBatch, ABadActionNamesItsGameAndChangesNothing) {
  GameBatch batch(2);
  Buffers buf(2);
  batch.reset(0, 1, buf.out);
  batch.reset(1, 2, buf.out);
  const int64_t actions[2] = {0, 4};
  const uint64_t seeds[2] = {0, 0};
  try {
    batch.step(actions, seeds, buf.out);
    FAIL() << "accepted action 4";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("game 1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(batch.game(0).board(), Game(1).board());
  EXPECT_THROW(GameBatch(0), std::invalid_argument);
  EXPECT_THROW(batch.game(2), std::out_of_range);
}

}  // namespace
}  // namespace baxter::game
