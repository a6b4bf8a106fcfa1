// Reproducible random numbers for the world's perturbations (encoder noise, the touch panel's jitter,
// drops and splits, the links' centre-of-mass offsets): splitmix64, so a seed gives the same numbers on
// every platform and compiler (the <random> distributions do not promise that).
#pragma once

#include <cmath>
#include <cstdint>

namespace baxter::sim {

class SeededNoise {
 public:
  explicit SeededNoise(std::uint64_t seed = 0) : state_(seed) {}

  // splitmix64's finaliser: a well-mixed 64-bit function of x.
  static std::uint64_t mix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  }
  static double to_unit(std::uint64_t x) { return double(x >> 11) * 0x1.0p-53; }  // [0, 1)

  std::uint64_t next() { return mix(state_++ * 0x632be59bd9b4e019ULL); }
  double uniform() { return to_unit(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // A standard normal (Box-Muller; two uniforms a number).
  double normal() {
    const double u = 1.0 - uniform(), v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
  }

  // A standard normal that depends only on (seed, a, b): the same reading gives the same noise however
  // often it is read.
  static double normal_at(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
    SeededNoise n(mix(mix(seed) ^ (a * 0xd1b54a32d192ed03ULL)) ^ (b * 0x8cb92ba72f3d8dd7ULL));
    return n.normal();
  }

 private:
  std::uint64_t state_;
};

}  // namespace baxter::sim
