#include "skein/controller/neighbour.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace skein {

namespace {
constexpr double kPositionLimitM = 1e8;  // anything farther is garbage, not a UAV
}  // namespace

std::string checkPlan(const NeighbourPlan& plan, int expected_plan_length) {
  // Every receiver checks every plan each step (N^2 per step in skein-sim): the message stream
  // is built only for a bad plan.
  auto say = [](auto&&... parts) {
    std::ostringstream os;
    (os << ... << parts);
    return os.str();
  };
  if (plan.plan_length != expected_plan_length)
    return say("plan length ", plan.plan_length, " (expected ", expected_plan_length, ")");
  if (plan.step < 0) return say("step ", plan.step, " (expected >= 0)");
  if (!std::isfinite(plan.distance_error_m) || plan.distance_error_m < 0)
    return say("distance_error_m ", plan.distance_error_m, " (expected finite, >= 0)");
  for (int s = 0; s <= plan.plan_length; ++s) {
    const Position& p = plan.positions[s];
    if (!p.allFinite() || std::abs(p.x()) > kPositionLimitM || std::abs(p.y()) > kPositionLimitM) {
      return say("positions[", s, "] (", p.x(), ", ", p.y(),
                 ") (expected finite, |.| <= 1e8 m)");
    }
  }
  return {};
}

double maxPlanStep(const NeighbourPlan& plan) {
  double m = 0;
  for (int s = 0; s < plan.plan_length; ++s)
    m = std::max(m, (plan.positions[s + 1] - plan.positions[s]).norm());
  return m;
}

void NeighbourPlanStore::insert(const NeighbourPlan& plan) {
  Ring& ring = plans_[plan.id];
  if (ring.slots.empty()) ring.slots.resize(static_cast<std::size_t>(depth_));
  // First held plan stamped at or after the new one (lower bound by stamp, newest first: the
  // new plan is nearly always the newest).
  int pos = ring.size;
  while (pos > 0 && ring.at(pos - 1).plan.step >= plan.step) --pos;
  if (pos < ring.size && ring.at(pos).plan.step == plan.step) {
    ring.at(pos) = {plan, maxPlanStep(plan)};  // a re-send of the same stamp replaces it
    return;
  }
  if (ring.size >= depth_) {
    if (pos == 0) return;  // older than everything held: like KEEP_LAST, not kept
    ring.head = (ring.head + 1) % depth_;  // the oldest goes
    --ring.size;
    --pos;
  }
  for (int i = ring.size; i > pos; --i) ring.at(i) = ring.at(i - 1);  // a late, older plan only
  ring.at(pos) = {plan, maxPlanStep(plan)};
  ++ring.size;
}

const StoredPlan* NeighbourPlanStore::newestStoredAtOrBefore(int sender,
                                                             std::int64_t latest_step) const {
  const auto found = plans_.find(sender);
  if (found == plans_.end()) return nullptr;
  const Ring& ring = found->second;
  for (int i = ring.size - 1; i >= 0; --i)
    if (ring.at(i).plan.step <= latest_step) return &ring.at(i);
  return nullptr;
}

const NeighbourPlan* NeighbourPlanStore::newestAtOrBefore(int sender,
                                                          std::int64_t latest_step) const {
  const StoredPlan* held = newestStoredAtOrBefore(sender, latest_step);
  return held ? &held->plan : nullptr;
}

bool mayInteract(const Position& own_position, double own_reach_m, const NeighbourPlan& plan,
                 double plan_max_step_m, std::int64_t k, int length, double distance_m) {
  const std::int64_t age = k - plan.step;
  if (age < 0 || plan.plan_length < 1) return true;  // not a plan alignPlan takes: keep it
  const std::int64_t m0 = std::min<std::int64_t>(age, plan.plan_length);
  const double reach = static_cast<double>(age + length - m0) * plan_max_step_m;
  const double d = (own_position - plan.positions[static_cast<std::size_t>(m0)]).norm();
  const double slack = 1.0 + 1e-9 * d;
  return !(d > distance_m + own_reach_m + reach + slack);  // NaN: kept
}

std::vector<int> NeighbourPlanStore::senders() const {
  std::vector<int> ids;
  ids.reserve(plans_.size());
  for (const auto& [id, ring] : plans_) ids.push_back(id);
  return ids;
}

PositionTrajectory alignPlan(const NeighbourPlan& plan, std::int64_t k, int length) {
  PositionTrajectory out{};
  const std::int64_t offset = k - plan.step;  // the plan's index of step k
  for (int s = 0; s <= length; ++s) {
    const std::int64_t idx = offset + s;
    if (idx <= plan.plan_length) {
      out[s] = plan.positions[static_cast<std::size_t>(idx)];
    } else if (s >= 2) {
      out[s] = 2.0 * out[s - 1] - out[s - 2];  // (3.8)
    } else {
      // Step k itself lies beyond the plan: extrapolate from the plan's last two points.
      const Position& last = plan.positions[plan.plan_length];
      const Position step = last - plan.positions[plan.plan_length - 1];
      out[s] = last + static_cast<double>(idx - plan.plan_length) * step;
    }
  }
  return out;
}

}  // namespace skein
