#pragma once
// Counter-based randomness: a stateless, portable hash of integers (the splitmix64 finaliser),
// so that every process draws the same value for the same (seed, ids, step) without a stream
// to keep in step: the delay model (neighbour.cpp) and the disturbed plant (disturbed_plant.cpp).
#include <cstdint>

namespace skein {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// One more id or counter folded into the hash h.
inline std::uint64_t hashIn(std::uint64_t h, std::uint64_t v) { return splitmix64(h ^ v); }

}  // namespace skein
