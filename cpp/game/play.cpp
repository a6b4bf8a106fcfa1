#include "game/play.h"

#include <time.h>

#include "game/game.h"

namespace baxter::game {
namespace {

// Decision time is this thread's CPU time, so that it means the same on a loaded machine.
double thread_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

constexpr uint64_t kPolicyStream = 0xA5A5A5A55A5A5A5AULL;  // separates move choices from spawns

void note_reach(const Game& g, GameRecord* r) {
  const int e = g.max_exponent();
  for (int k = 0; k <= e; ++k)
    if (r->first_reach[k] < 0) r->first_reach[k] = g.moves();
}

GameRecord start_record(uint64_t seed) {
  GameRecord r;
  r.seed = seed;
  r.first_reach.fill(-1);
  return r;
}

void finish(const Game& g, GameRecord* r) {
  r->score = g.score();
  r->moves = g.moves();
  r->max_exponent = g.max_exponent();
}

}  // namespace

GameRecord play_random_game(uint64_t seed, int max_moves) {
  // The hot loop of evaluation and of the benchmark: raw boards, each successor computed once, the
  // maximum tile re-read only after a merge. Spawns follow Game(seed) exactly.
  Game g(seed);
  Board b = g.board();
  Xoshiro256 rng = g.rng();
  Xoshiro256 policy(seed ^ kPolicyStream);
  GameRecord r = start_record(seed);
  int best = max_exponent(b);
  for (int k = 0; k <= best; ++k) r.first_reach[k] = 0;
  int moves = 0;
  uint64_t score = 0;
  while (max_moves < 0 || moves < max_moves) {
    Board next[kNumActions];
    int legal[kNumActions];
    int n = 0;
    for (int a = 0; a < kNumActions; ++a) {
      next[a] = slide(b, a);
      if (next[a] != b) legal[n++] = a;
    }
    if (n == 0) break;
    const int a = legal[policy.below(static_cast<uint32_t>(n))];
    uint32_t gain = 0;
    slide(b, a, &gain);
    b = spawn_tile(next[a], rng);
    score += gain;
    ++moves;
    if (gain || best < 2) {  // a merge, or a spawned 4 on a board of 2s
      const int e = max_exponent(b);
      for (int k = best + 1; k <= e; ++k) r.first_reach[k] = moves;
      if (e > best) best = e;
    }
  }
  r.score = score;
  r.moves = moves;
  r.max_exponent = best;
  return r;
}

GameRecord play_expectimax_game(uint64_t seed, const ExpectimaxSettings& s, int max_moves) {
  Game g(seed);
  Expectimax search(s);
  GameRecord r = start_record(seed);
  note_reach(g, &r);
  while (max_moves < 0 || g.moves() < max_moves) {
    const double t0 = thread_cpu_s();
    const ExpectimaxResult res = search.search(g.board());
    r.decision_s += thread_cpu_s() - t0;
    if (res.action < 0) break;
    g.step(res.action);
    note_reach(g, &r);
  }
  finish(g, &r);
  return r;
}

uint64_t play_random_batch(int n_games, uint64_t seed, std::vector<GameRecord>* records) {
  uint64_t steps = 0;
  if (records) records->clear();
  for (int i = 0; i < n_games; ++i) {
    GameRecord r = play_random_game(seed + static_cast<uint64_t>(i));
    steps += static_cast<uint64_t>(r.moves);
    if (records) records->push_back(r);
  }
  return steps;
}

}  // namespace baxter::game
