#pragma once
// The one percentile definition of every report (run summaries, latencies, benchmarks), so that
// a p99 means the same number wherever it is printed.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace skein {

// Nearest-rank percentile: with the n values sorted ascending, the p-th percentile (0 < p <= 100)
// is the value of rank r = ceil(p/100 * n), 1-based, clamped to [1, n]. So p50 of [1,2,3,4] is 2
// (r = 2), p99 of [1..100] is 99, p99 of fewer than 100 values is the maximum. Empty: nullopt.
template <typename T>
std::optional<T> percentile(std::vector<T> values, double p) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  // Guard against p/100*n landing a hair above an integer through rounding (e.g. 0.29*100).
  auto rank = static_cast<long long>(std::ceil(p / 100.0 * n - 1e-9));
  rank = std::clamp<long long>(rank, 1, static_cast<long long>(values.size()));
  return values[static_cast<std::size_t>(rank - 1)];
}

}  // namespace skein
