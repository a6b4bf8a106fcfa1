// Game-engine throughput, single-threaded, on boards from random play. Prints JSON:
//   slide_moves_per_s        table slide, a random direction each call
//   random_game_steps_per_s  whole random games: legal-move check, move, spawn
//   baseline_slide_moves_per_s  the straightforward value-array slide (slide_values), same boards
// Times are thread CPU seconds. Usage: bench_game [seconds_per_measurement=1.0]
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "game/game.h"
#include "game/move_tables.h"
#include "game/play.h"
#include "game/values.h"

using namespace baxter::game;

// Thread CPU time, not wall time: the figure stays honest when other processes share the cores.
double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

namespace {

std::vector<Board> boards_from_random_play(size_t n) {
  std::vector<Board> out;
  Xoshiro256 rng(123);
  uint64_t seed = 0;
  while (out.size() < n) {
    Game g(seed++);
    while (!g.over() && out.size() < n) {
      out.push_back(g.board());
      const int mask = g.legal();
      int a;
      do a = static_cast<int>(rng.below(4)); while (!(mask >> a & 1));
      g.step(a);
    }
  }
  return out;
}

template <class F>
double rate(double seconds, F&& body) {  // calls/s of body(iterations) over at least `seconds`
  uint64_t n = 1 << 16;
  for (;;) {
    const double t0 = cpu_now();
    body(n);
    const double dt = cpu_now() - t0;
    if (dt >= seconds) return n / dt;
    n *= 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.0;
  const std::vector<Board> boards = boards_from_random_play(1 << 12);
  const size_t mask = boards.size() - 1;
  move_tables();
  volatile Board sink = 0;

  const double slide_rate = rate(seconds, [&](uint64_t n) {
    uint64_t x = 0x9E3779B97F4A7C15ULL;
    Board acc = 0;
    for (uint64_t i = 0; i < n; ++i) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;  // xorshift64: a direction and a board each call
      acc ^= slide(boards[(x >> 8) & mask], static_cast<int>(x & 3));
    }
    sink = acc;
  });

  const double baseline_rate = rate(seconds / 4, [&](uint64_t n) {
    uint64_t x = 0x9E3779B97F4A7C15ULL;
    int64_t acc = 0;
    Values out{};
    for (uint64_t i = 0; i < n; ++i) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      acc += slide_values(to_values(boards[(x >> 8) & mask]), static_cast<int>(x & 3), &out) + out[0];
    }
    sink = static_cast<Board>(acc);
  });

  uint64_t steps_total = 0;
  double game_seconds = 0;
  for (uint64_t seed = 0; game_seconds < seconds; seed += 1000) {
    const double t0 = cpu_now();
    steps_total += play_random_batch(1000, seed);
    game_seconds += cpu_now() - t0;
  }
  const double game_rate = steps_total / game_seconds;

  std::printf(
      "{\"slide_moves_per_s\": %.0f, \"random_game_steps_per_s\": %.0f, \"baseline_slide_moves_per_s\": %.0f, "
      "\"slide_speedup_vs_baseline\": %.1f}\n",
      slide_rate, game_rate, baseline_rate, slide_rate / baseline_rate);
  return sink == 42 ? 1 : 0;
}
