#pragma once
// Seeded draws that give the same numbers on every platform (unlike
// std::uniform_real_distribution, whose algorithm is implementation-defined): the random starts
// and the sweep families. Internal to skein_scenario.
#include <cstdint>
#include <random>

namespace skein::uniform_draw {

// Uniform in [0, 1) from the top 53 bits.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}
inline double uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * uniform01(rng);
}
// Uniform over the integers lo..hi (inclusive), from one draw.
inline int uniformInt(std::mt19937_64& rng, int lo, int hi) {
  const int n = hi - lo + 1;
  const int k = static_cast<int>(uniform01(rng) * n);
  return lo + (k < n ? k : n - 1);
}

}  // namespace skein::uniform_draw
