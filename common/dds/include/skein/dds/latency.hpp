#pragma once
// Latency statistics of a distributed run (exact ones of a list of samples: skein::percentile):
// the log-scale histogram (8 buckets per factor 2, ~9 % wide) in which agents report their plan
// delivery latencies to the ground station (AgentStatus.plan_delivery_histogram), so that the
// ground station can aggregate every agent's samples without receiving them one by one.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace skein::dds {

class LatencyHistogram {
 public:
  static constexpr int kPerOctave = 8;
  explicit LatencyHistogram(int buckets = 160) : counts_(static_cast<std::size_t>(buckets), 0) {}

  void add(double us) {
    int b = 0;
    if (us >= 1) b = static_cast<int>(std::floor(std::log2(us) * kPerOctave));
    b = std::clamp(b, 0, static_cast<int>(counts_.size()) - 1);
    ++counts_[static_cast<std::size_t>(b)];
    ++count_;
    max_us_ = std::max(max_us_, us);
  }
  // Adds another agent's histogram (same bucket layout; extra buckets fold into the last).
  void merge(const std::vector<std::uint32_t>& counts, std::uint64_t count, double max_us) {
    for (std::size_t b = 0; b < counts.size(); ++b)
      counts_[std::min(b, counts_.size() - 1)] += counts[b];
    count_ += count;
    max_us_ = std::max(max_us_, max_us);
  }
  // The p-th percentile: the geometric middle of the bucket holding it (at most the largest).
  double percentile(double p) const {
    if (count_ == 0) return 0;
    const double want = std::max(1.0, std::ceil(p / 100.0 * static_cast<double>(count_)));
    double seen = 0;
    for (std::size_t b = 0; b < counts_.size(); ++b) {
      seen += counts_[b];
      if (seen >= want)
        return std::min(max_us_, std::exp2((static_cast<double>(b) + 0.5) / kPerOctave));
    }
    return max_us_;
  }
  const std::vector<std::uint32_t>& counts() const { return counts_; }
  std::uint64_t count() const { return count_; }
  double maxUs() const { return max_us_; }

 private:
  std::vector<std::uint32_t> counts_;
  std::uint64_t count_ = 0;
  double max_us_ = 0;
};

}  // namespace skein::dds
