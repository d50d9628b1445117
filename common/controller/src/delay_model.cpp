#include "skein/controller/delay_model.hpp"

#include <algorithm>
#include <cmath>

#include <sstream>

#include "skein/model/counter_hash.hpp"

namespace skein {

namespace {
template <typename... T>
std::string say(const T&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  return os.str();
}
// A stateless, portable hash of (seed, a, b, c) (counter_hash.hpp).
std::uint64_t hash4(std::uint64_t seed, std::uint64_t tag, int a, int b, std::int64_t c) {
  std::uint64_t h = splitmix64(seed ^ tag);
  h = hashIn(h, static_cast<std::uint32_t>(a));
  h = hashIn(h, static_cast<std::uint32_t>(b));
  return hashIn(h, static_cast<std::uint64_t>(c));
}
double unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }  // [0, 1)

constexpr std::uint64_t kTagDelay = 0x64656c6179ULL;    // "delay"
constexpr std::uint64_t kTagDrop = 0x64726f70ULL;       // "drop"
constexpr std::uint64_t kTagLatency = 0x6c6174ULL;      // "lat"
constexpr std::uint64_t kTagBurst = 0x6275727374ULL;    // "burst"
constexpr std::uint64_t kTagOutage = 0x6f7574ULL;       // "out"
constexpr std::uint64_t kTagRange = 0x72616e6765ULL;    // "range"

// The mean bad spell in steps (at least one) and the chain's per-step probabilities.
double burstSteps(const DelayModelParams& p, double dt_s) { return std::max(1.0, p.burst_s / dt_s); }

std::pair<int, int> linkOf(int a, int b) { return {std::min(a, b), std::max(a, b)}; }
}  // namespace

Range linkKeyRangeIn(const LinkKey& k, const DelayModelParams& p) {
  Range r = k.range;
  if (!k.at_most) return r;
  for (const LinkKey& o : kLinkKeys)
    if (std::string_view(o.key) == k.at_most) r.hi = p.*o.field;
  r.hi_name = k.at_most;
  return r;
}

int maxDueAgeSteps(const DelayModelParams& p, double dt_s) {
  const int paper = 1 + p.max_steps;
  if (p.latency_ms <= 0 || !(dt_s > 0)) return paper;
  const double steps = std::ceil((p.latency_ms + p.jitter_ms) * 1e-3 / dt_s - 1e-9);
  return std::max(paper, static_cast<int>(std::min(steps, 1e6)));
}

std::string delayModelProblem(const DelayModelParams& p, double dt_s) {
  auto bad = [](const char* key, double v, const std::string& want) {
    return say("delay ", key, " ", v, ": expected ", want);
  };
  for (const LinkKey& k : kLinkKeys) {
    const Range r = linkKeyRangeIn(k, p);
    const double v = p.*k.field;
    if (!std::isfinite(v) || !r.contains(v)) return bad(k.key, v, r.describe("a number"));
  }
  if (p.burst_loss > 0 && !(p.burst_s > 0)) return bad("burst_s", p.burst_s, "> 0 with burst_loss > 0");
  if (p.range_half_loss_m > 0 && !(p.range_width_m > 0))
    return bad("range_width_m", p.range_width_m, "> 0 with range_half_loss_m > 0");
  if (!(dt_s > 0)) return {};
  if (p.burst_loss > 0) {
    // Good spells last 1 / enter_bad steps on average; they cannot be shorter than a step.
    const double b = burstSteps(p, dt_s);
    const double longest_loss = b / (b + 1);
    if (p.burst_loss > longest_loss)
      return say("delay burst_loss ", p.burst_loss, ": expected <= ", longest_loss, " with bursts of ",
                 p.burst_s, " s at dt_s ", dt_s, " (good spells would be shorter than a step)");
  }
  const int age = maxDueAgeSteps(p, dt_s);
  if (age > kMaxDelaySteps + 1)
    return say("delay latency_ms ", p.latency_ms, " + jitter_ms ", p.jitter_ms, ": plans up to ", age,
               " steps old at dt_s ", dt_s, "; expected at most ", kMaxDelaySteps + 1,
               " (the plan stores' depth)");
  return {};
}

std::string describeDelayModel(const DelayModelParams& p) {
  std::string s = say("d ", p.min_steps, "..", p.max_steps, ", drop ", p.drop_probability);
  if (p.latency_ms > 0) s += say(", latency ", p.latency_ms, "+-", p.jitter_ms, " ms");
  if (p.burst_loss > 0) s += say(", bursts ", p.burst_loss, " of ", p.burst_s, " s");
  if (p.outage_s > 0) s += say(", outages ", p.outage_s, " s every ", p.outage_every_s, " s");
  if (p.range_half_loss_m > 0)
    s += say(", half lost at ", p.range_half_loss_m, " m (width ", p.range_width_m, " m)");
  return s + say(", seed ", p.seed);
}

DelayModel::DelayModel(DelayModelParams p, double dt_s) : p_(p), dt_s_(dt_s) {
  if (p_.burst_loss > 0 && dt_s_ > 0) {
    // Stationary bad share pi = enter / (enter + leave); a bad spell lasts 1 / leave steps.
    leave_bad_ = 1.0 / burstSteps(p_, dt_s_);
    enter_bad_ = std::min(1.0, leave_bad_ * p_.burst_loss / (1.0 - p_.burst_loss));
  }
}

int DelayModel::extraDelaySteps(int receiver, int sender, std::int64_t step) const {
  const int span = p_.max_steps - p_.min_steps;
  if (span <= 0) return p_.min_steps;
  const std::uint64_t h = hash4(p_.seed, kTagDelay, receiver, sender, step);
  return p_.min_steps + static_cast<int>(h % static_cast<std::uint64_t>(span + 1));
}

int DelayModel::dueAgeSteps(int receiver, int sender, std::int64_t stamp) const {
  if (p_.latency_ms <= 0 || !(dt_s_ > 0)) return 1;
  const double u = unit(hash4(p_.seed, kTagLatency, receiver, sender, stamp));
  const double latency_s = std::max(0.0, p_.latency_ms + p_.jitter_ms * (2 * u - 1)) * 1e-3;
  return std::max(1, static_cast<int>(std::ceil(latency_s / dt_s_ - 1e-9)));
}

bool DelayModel::droppedIndependently(int receiver, int sender, std::int64_t stamp) const {
  if (p_.drop_probability <= 0) return false;
  return unit(hash4(p_.seed, kTagDrop, receiver, sender, stamp)) < p_.drop_probability;
}

bool DelayModel::linkInBadState(int a, int b, std::int64_t stamp) {
  if (enter_bad_ <= 0 || stamp < 0) return false;
  const auto [lo, hi] = linkOf(a, b);
  Chain& c = chains_[{lo, hi}];
  if (c.stamp < 0 || stamp < c.stamp - 63) {  // (re)start the chain at stamp 0, stationary
    c.stamp = 0;
    c.history = unit(hash4(p_.seed, kTagBurst, lo, hi, 0)) < p_.burst_loss ? 1 : 0;
  }
  while (c.stamp < stamp) {
    ++c.stamp;
    const bool was_bad = (c.history & 1) != 0;
    const double u = unit(hash4(p_.seed, kTagBurst, lo, hi, c.stamp));
    const bool bad = was_bad ? !(u < leave_bad_) : (u < enter_bad_);
    c.history = (c.history << 1) | (bad ? 1 : 0);
  }
  return ((c.history >> (c.stamp - stamp)) & 1) != 0;
}

bool DelayModel::linkInOutage(int a, int b, std::int64_t stamp) const {
  if (!(p_.outage_s > 0) || !(p_.outage_every_s > 0) || stamp < 0) return false;
  const auto [lo, hi] = linkOf(a, b);
  const double t = static_cast<double>(stamp) * dt_s_;
  const double window = std::floor(t / p_.outage_every_s);
  const double start = unit(hash4(p_.seed, kTagOutage, lo, hi, static_cast<std::int64_t>(window))) *
                       (p_.outage_every_s - p_.outage_s);
  const double into = t - window * p_.outage_every_s;
  return into >= start && into < start + p_.outage_s;
}

double DelayModel::rangeLossProbability(double range_m) const {
  if (!(p_.range_half_loss_m > 0) || !std::isfinite(range_m)) return 0;
  return 1.0 / (1.0 + std::exp(-(range_m - p_.range_half_loss_m) / p_.range_width_m));
}

bool DelayModel::lost(int receiver, int sender, std::int64_t stamp, double range_m) {
  if (droppedIndependently(receiver, sender, stamp)) return true;
  if (!p_.hasLink()) return false;
  if (linkInOutage(receiver, sender, stamp) || linkInBadState(receiver, sender, stamp)) return true;
  const double p = rangeLossProbability(range_m);
  return p > 0 && unit(hash4(p_.seed, kTagRange, receiver, sender, stamp)) < p;
}

}  // namespace skein
