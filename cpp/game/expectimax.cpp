#include "game/expectimax.h"

#include <chrono>
#include <cmath>
#include <memory>

#include "game/move_tables.h"

namespace baxter::game {
namespace {

// Row heuristic weights (exponents as "ranks"). The constants follow the widely used tuned
// expectimax evaluation for 2048; they are ours to change and are exercised by the reach-rate tests.
constexpr double kLostPenalty = 200000.0;
constexpr double kMonoPower = 4.0;
constexpr double kMonoWeight = 47.0;
constexpr double kSumPower = 3.5;
constexpr double kSumWeight = 11.0;
constexpr double kMergeWeight = 700.0;
constexpr double kEmptyWeight = 270.0;

struct RowHeuristic {
  float score[65536];
};

std::unique_ptr<RowHeuristic> build_row_heuristic() {
  auto h = std::make_unique<RowHeuristic>();
  for (uint32_t r = 0; r < 65536; ++r) {
    int line[4];
    for (int c = 0; c < 4; ++c) line[c] = (r >> (4 * c)) & 0xF;
    double sum = 0;
    int empty = 0, merges = 0, prev = 0, counter = 0;
    for (int c = 0; c < 4; ++c) {
      const int rank = line[c];
      sum += std::pow(rank, kSumPower);
      if (rank == 0) {
        ++empty;
      } else {
        if (prev == rank) {
          ++counter;
        } else if (counter > 0) {
          merges += 1 + counter;
          counter = 0;
        }
        prev = rank;
      }
    }
    if (counter > 0) merges += 1 + counter;
    double mono_left = 0, mono_right = 0;
    for (int c = 1; c < 4; ++c) {
      const double a = std::pow(line[c - 1], kMonoPower), b = std::pow(line[c], kMonoPower);
      if (line[c - 1] > line[c])
        mono_left += a - b;
      else
        mono_right += b - a;
    }
    h->score[r] = static_cast<float>(kLostPenalty + kEmptyWeight * empty + kMergeWeight * merges -
                                     kMonoWeight * std::min(mono_left, mono_right) - kSumWeight * sum);
  }
  return h;
}

const RowHeuristic& row_heuristic() {
  static const std::unique_ptr<RowHeuristic> h = build_row_heuristic();
  return *h;
}

// 64 K entries x 16 B = 1 MB: it stays in the core's L2 cache. A 16 MB table held as many useful
// entries (a depth-4 search stores far fewer than 64 K) but missed the cache on nearly every probe,
// which made the whole search about 25 % slower (benchmarks/RESULTS.md).
constexpr size_t kTableBits = 16;

}  // namespace

double expectimax_eval(Board b) {
  const RowHeuristic& h = row_heuristic();
  const Board t = transpose(b);
  return static_cast<double>(h.score[row(b, 0)]) + h.score[row(b, 1)] + h.score[row(b, 2)] + h.score[row(b, 3)] +
         h.score[row(t, 0)] + h.score[row(t, 1)] + h.score[row(t, 2)] + h.score[row(t, 3)];
}

Expectimax::Expectimax(const ExpectimaxSettings& s) : settings_(s), table_(size_t{1} << kTableBits) {
  for (auto& e : table_) e = Entry{0, 0.f, 0, 0};
  move_tables();
  row_heuristic();
}

Expectimax::Entry* Expectimax::lookup(Board b) {
  uint64_t h = b * 0x9E3779B97F4A7C15ULL;
  return &table_[h >> (64 - kTableBits)];
}

double Expectimax::max_node(Board b, double prob, int depth) {
  double best = 0;  // no legal move: the game is lost, worth 0
  for (int a = 0; a < kNumActions; ++a) {
    const Board nb = slide(b, a);
    if (nb == b) continue;
    const double v = chance_node(nb, prob, depth + 1);
    if (v > best) best = v;
  }
  return best;
}

double Expectimax::chance_node(Board b, double prob, int depth) {
  if (prob < settings_.prob_cutoff || depth >= depth_limit_) {
    ++nodes_;
    return expectimax_eval(b);
  }
  Entry* e = nullptr;
  if (depth < settings_.cache_depth) {
    e = lookup(b);
    // A value searched from this depth or shallower (i.e. at least as deep below) is good enough.
    if (e->generation == generation_ && e->board == b && e->depth <= depth) return e->value;
  }
  const int empty = count_empty(b);
  const double p = prob / empty;
  double total = 0;
  Board tmp = b;
  Board tile = 1;
  while (tile) {
    if ((tmp & 0xF) == 0) {
      total += max_node(b | tile, p * 0.9, depth) * 0.9;
      total += max_node(b | (tile << 1), p * 0.1, depth) * 0.1;
    }
    tmp >>= 4;
    tile <<= 4;
  }
  const double value = total / empty;
  if (e) *e = Entry{b, static_cast<float>(value), generation_, static_cast<uint8_t>(depth)};
  return value;
}

ExpectimaxResult Expectimax::search(Board b) {
  ExpectimaxResult result;
  const auto start = std::chrono::steady_clock::now();
  const int adaptive = std::max(settings_.min_depth, count_distinct(b) - 2);
  const bool timed = settings_.time_budget_s > 0;
  int depth = timed ? settings_.min_depth : std::min(adaptive, settings_.max_depth);
  int last = timed ? settings_.max_depth : depth;
  nodes_ = 0;
  for (; depth <= last; ++depth) {
    const uint64_t nodes_before = nodes_;
    if (++generation_ == 0) {  // wrapped: clear stale entries once every 65535 searches
      for (auto& en : table_) en.generation = 0;
      generation_ = 1;
    }
    depth_limit_ = depth;
    ExpectimaxResult r;
    r.depth = depth;
    double best = -1;
    for (int a = 0; a < kNumActions; ++a) {
      const Board nb = slide(b, a);
      if (nb == b) continue;
      const double v = chance_node(nb, 1.0, 0);
      r.values[a] = v;
      if (v > best) {
        best = v;
        r.action = a;
        r.value = v;
      }
    }
    result = r;
    if (result.action < 0) break;
    if (timed) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      // The next depth costs several times this one: stop unless there is clearly time for it.
      if (elapsed * 4 > settings_.time_budget_s) break;
    } else if (depth == last && depth < std::min(adaptive, settings_.extend_max_depth) &&
               nodes_ - nodes_before < settings_.extend_nodes) {
      // Cheap at this depth, so affordable one deeper - toward the depth the board asks for (distinct
      // tiles - 2), which max_depth had capped.
      ++last;
    }
  }
  result.nodes = nodes_;
  return result;
}

}  // namespace baxter::game
