#pragma once
// The emulated communication model a receiver applies to its neighbours' plans: the paper's
// whole-step delay (age 1 + d, d uniform in min..max steps, section 4) with independent loss, and
// a link beyond whole steps: latency with jitter, bursty loss (a Gilbert–Elliott channel), link
// outages and loss rising with range. Every draw is a counter hash of (seed, link, stamp), so the
// in-process simulator and every agent process age and lose the same plans.
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>

#include "skein/model/range.hpp"

namespace skein {

// Longest plan delay d_max, for the scenario file, the QoS profiles' properties and the received
// Mission alike, so a delay skein-sim runs is one the DDS agents run too; small, as every plan
// store keeps that many per sender. The latency's longest age is bound by it too.
constexpr int kMaxDelaySteps = 20;

struct DelayModelParams {
  int min_steps = 0;   // d >= min_steps
  int max_steps = 0;   // d <= max_steps (d_max)
  double drop_probability = 0;  // share of plans lost independently (per receiver, sender, stamp)
  std::uint64_t seed = 1;
  // A plan made at its step's instant t_k' arrives latency_ms +- jitter_ms (uniform) later and is
  // used from the first step at or after it, never before the next step (age >= 1).
  double latency_ms = 0;
  double jitter_ms = 0;  // <= latency_ms
  // Gilbert–Elliott channel per link (both directions): the share of steps the link spends in its
  // bad state, where every plan is lost, and the mean length of a bad spell.
  double burst_loss = 0;
  double burst_s = 0;
  // Each link is down for outage_s once in every window of outage_every_s, at a time drawn per
  // link and window (0: never).
  double outage_every_s = 0;
  double outage_s = 0;
  // A plan is lost with probability 1 / (1 + exp(-(r - range_half_loss_m) / range_width_m)) at
  // range r between sender and receiver (0: no loss with range).
  double range_half_loss_m = 0;
  double range_width_m = 0;

  bool operator==(const DelayModelParams& o) const {
    return min_steps == o.min_steps && max_steps == o.max_steps &&
           drop_probability == o.drop_probability && seed == o.seed && latency_ms == o.latency_ms &&
           jitter_ms == o.jitter_ms && burst_loss == o.burst_loss && burst_s == o.burst_s &&
           outage_every_s == o.outage_every_s && outage_s == o.outage_s &&
           range_half_loss_m == o.range_half_loss_m && range_width_m == o.range_width_m;
  }
  bool operator!=(const DelayModelParams& o) const { return !(*this == o); }
  // Anything beyond the paper's model (which keeps the paper's runs bitwise as they were).
  bool hasLink() const {
    return latency_ms > 0 || burst_loss > 0 || outage_s > 0 || range_half_loss_m > 0;
  }
};

// The link's keys (a scenario's delay.<key>, a --qos file's skein.delay.<key>), each with its
// range and the key its value may not exceed (or null): one list for delayModelProblem, the
// loader, the --qos reader and the scenario ranges table (scenario_ranges.hpp).
struct LinkKey {
  const char* key;
  double DelayModelParams::*field;
  Range range;
  const char* at_most;  // another key of this list
};
inline constexpr LinkKey kLinkKeys[] = {
    {"latency_ms", &DelayModelParams::latency_ms, Range::closed(0, 1e4), nullptr},
    {"jitter_ms", &DelayModelParams::jitter_ms, Range::closed(0, 1e4), "latency_ms"},
    {"burst_loss", &DelayModelParams::burst_loss, Range::closed(0, 0.9), nullptr},
    {"burst_s", &DelayModelParams::burst_s, Range::closed(0, 600), nullptr},
    {"outage_every_s", &DelayModelParams::outage_every_s, Range::closed(0, 1e6), nullptr},
    {"outage_s", &DelayModelParams::outage_s, Range::closed(0, 1e6), "outage_every_s"},
    {"range_half_loss_m", &DelayModelParams::range_half_loss_m, Range::closed(0, 1e7), nullptr},
    {"range_width_m", &DelayModelParams::range_width_m, Range::closed(0, 1e6), nullptr},
};
// The range of link key `key` (one of kLinkKeys), for the scenario ranges table.
constexpr Range linkKeyRange(std::string_view key) {
  for (const LinkKey& k : kLinkKeys)
    if (key == k.key) return k.range;
  return Range::any();
}

// Key k's range in model p: its own, capped by the value of its at_most key.
Range linkKeyRangeIn(const LinkKey& k, const DelayModelParams& p);

// Empty when the model can be flown with period dt_s, else what is wrong (naming the key).
std::string delayModelProblem(const DelayModelParams& p, double dt_s);
// One line for people: "d 0..2, drop 0.2, latency 1000+-300 ms, bursts 20 % of 2 s, seed 1".
std::string describeDelayModel(const DelayModelParams& p);
// The oldest age (steps) a plan can have when it first becomes usable (1 + d_max, or the
// latency's), which sizes the plan stores.
int maxDueAgeSteps(const DelayModelParams& p, double dt_s);

class DelayModel {
 public:
  DelayModel(DelayModelParams p, double dt_s);

  // The paper's d for the receiver's step k: it may use plans stamped <= k - 1 - d.
  int extraDelaySteps(int receiver, int sender, std::int64_t step) const;
  // Steps after its stamp at which the plan first may be used (1 without latency).
  int dueAgeSteps(int receiver, int sender, std::int64_t stamp) const;
  // Whether the plan of `stamp` from `sender` is lost: independent loss, the link's bad state or
  // outage, or range (`range_m` between the two at the stamp; NaN: not known, no range loss).
  // Not const: the link's channel state is carried from stamp to stamp (a deterministic chain).
  bool lost(int receiver, int sender, std::int64_t stamp, double range_m);

  // The parts of lost(), for tests and the study.
  bool droppedIndependently(int receiver, int sender, std::int64_t stamp) const;
  bool linkInBadState(int a, int b, std::int64_t stamp);
  bool linkInOutage(int a, int b, std::int64_t stamp) const;
  double rangeLossProbability(double range_m) const;

  const DelayModelParams& params() const { return p_; }

 private:
  struct Chain {
    std::int64_t stamp = -1;    // the newest stamp evaluated
    std::uint64_t history = 0;  // bit i: bad state at stamp - i
  };
  DelayModelParams p_;
  double dt_s_;
  double enter_bad_ = 0, leave_bad_ = 0;  // per-step transition probabilities
  std::map<std::pair<int, int>, Chain> chains_;  // per link (lower id, higher id)
};

}  // namespace skein
