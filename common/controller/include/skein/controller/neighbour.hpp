#pragma once
// Neighbours' predicted trajectories: storage by sender and step, and alignment with linear
// extrapolation (3.8). The communication model that ages and loses them is delay_model.hpp.
#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "skein/controller/delay_model.hpp"
#include "skein/model/types.hpp"

namespace skein {

// What UAV j publishes at its step k': p_j(k'+s | k'), s = 0..L (L = plan_length: the
// published plan's steps, ControllerParams::planLength()).
struct NeighbourPlan {
  int id = 0;
  std::int64_t step = 0;
  int plan_length = 0;
  PositionTrajectory positions{};
  double distance_error_m = 0;
  bool obstacle_active = false;
};

// Empty when the plan is usable, otherwise what is wrong with it (non-finite or out of range).
std::string checkPlan(const NeighbourPlan& plan, int expected_plan_length);

// Longest step between consecutive points of a plan, max_s |p(s+1) - p(s)|. It bounds how far
// the plan's points, and the linear extrapolation (3.8) of its last segment, move per step.
double maxPlanStep(const NeighbourPlan& plan);

// A held plan and what the interaction-range test needs of it, computed once on insertion.
struct StoredPlan {
  NeighbourPlan plan;
  double max_step_m = 0;  // maxPlanStep(plan)
};

// Holds the last few plans of each sender (ring of `depth`, like a KEEP_LAST history).
class NeighbourPlanStore {
 public:
  explicit NeighbourPlanStore(int depth = 8) : depth_(std::max(1, depth)) {}
  // Keeps the plan unless one with the same or a newer stamp is already held... older plans
  // that arrive late are still kept if there is room (history is ordered by stamp).
  void insert(const NeighbourPlan& plan);
  // Newest plan of `sender` stamped at or before `latest_step`, or nullptr.
  const NeighbourPlan* newestAtOrBefore(int sender, std::int64_t latest_step) const;
  const StoredPlan* newestStoredAtOrBefore(int sender, std::int64_t latest_step) const;
  // Newest plan of `sender` stamped at or before `latest_step` for which usable(plan) holds.
  template <class Usable>
  const StoredPlan* newestStoredWhere(int sender, std::int64_t latest_step, Usable&& usable) const {
    const auto found = plans_.find(sender);
    if (found == plans_.end()) return nullptr;
    const Ring& ring = found->second;
    for (int i = ring.size - 1; i >= 0; --i) {
      const StoredPlan& held = ring.at(i);
      if (held.plan.step <= latest_step && usable(held.plan)) return &held;
    }
    return nullptr;
  }
  std::vector<int> senders() const;
  // Calls f(sender) for every sender held, in ascending id, without allocating.
  template <class F>
  void forEachSender(F&& f) const {
    for (const auto& entry : plans_) f(entry.first);
  }
  void clear() { plans_.clear(); }

 private:
  // One sender's plans, ascending stamp, in a circular buffer: the usual insertion (a newer
  // stamp when full) drops the oldest by moving `head`, not the ~0.5 kB plans behind it (at
  // 100 UAVs every agent inserts 99 plans a step).
  struct Ring {
    std::vector<StoredPlan> slots;  // depth_ of them once the first plan came
    int head = 0;                   // slot of the oldest plan
    int size = 0;
    StoredPlan& at(int i) { return slots[static_cast<std::size_t>((head + i) % static_cast<int>(slots.size()))]; }
    const StoredPlan& at(int i) const {
      return slots[static_cast<std::size_t>((head + i) % static_cast<int>(slots.size()))];
    }
  };
  int depth_;
  std::map<int, Ring> plans_;  // per sender
};

// Interaction-range test: false only when the neighbour's aligned trajectory
// p_j(k+s | k'), s = 0..length (alignPlan of `plan` at step k), cannot come within
// `distance_m` of this UAV at any s, given that this UAV is at `own_position` at step k and
// moves at most `own_reach_m` over those steps. O(1), before any alignment: with a =
// k - k' and m0 = min(a, L_plan), every aligned point lies within (a + length - m0) *
// max_step_m of the plan's point m0 (its points and the extrapolation advance at most
// max_step_m per step), so the pair stays farther apart than
// |own - p_j(m0)| - own_reach_m - (a + length - m0) * max_step_m. A 1 m slack covers rounding.
// With distance_m = 2 d_D an excluded neighbour contributes no inter-UAV penalty term: the
// penalty (3.6) is taken only for pairs inside 2 d_D at s = 0.
bool mayInteract(const Position& own_position, double own_reach_m, const NeighbourPlan& plan,
                 double plan_max_step_m, std::int64_t k, int length, double distance_m);

// p_j(k+s), s = 0..length from a plan stamped k' <= k: the plan's points where k+s <= k'+L,
// extrapolated linearly beyond, (3.8). `length`: N in paper mode, L in safe mode (planLength()).
PositionTrajectory alignPlan(const NeighbourPlan& plan, std::int64_t k, int length);

}  // namespace skein
