#pragma once
// Neighbours' predicted trajectories: storage by sender and step, the seeded delay model
// (age 1 + d, d in min..max steps), and alignment with linear extrapolation (3.8).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "skein/types.hpp"

namespace skein {

// What UAV j publishes at its step k': p_j(k'+s | k'), s = 0..N.
struct NeighbourPlan {
  int id = 0;
  std::int64_t step = 0;
  int horizon = 0;
  PositionTrajectory positions{};
  double distance_error_m = 0;
  bool obstacle_active = false;
};

// Empty when the plan is usable, otherwise what is wrong with it (non-finite or out of range).
std::string checkPlan(const NeighbourPlan& plan, int expected_horizon);

struct DelayModelParams {
  int min_steps = 0;   // d >= min_steps
  int max_steps = 0;   // d <= max_steps (d_max)
  double drop_probability = 0;  // share of plans lost (per receiver, sender, stamp)
  std::uint64_t seed = 1;
};

// Deterministic and stateless: the same (receiver, sender, step) gives the same d in the
// in-process simulator and in every agent process.
class DelayModel {
 public:
  explicit DelayModel(DelayModelParams p = {}) : p_(p) {}
  int extraDelaySteps(int receiver, int sender, std::int64_t step) const;
  bool dropped(int receiver, int sender, std::int64_t plan_step) const;
  const DelayModelParams& params() const { return p_; }

 private:
  DelayModelParams p_;
};

// Holds the last few plans of each sender (ring of `depth`, like a KEEP_LAST history).
class NeighbourPlanStore {
 public:
  explicit NeighbourPlanStore(int depth = 8) : depth_(depth) {}
  // Keeps the plan unless one with the same or a newer stamp is already held... older plans
  // that arrive late are still kept if there is room (history is ordered by stamp).
  void insert(const NeighbourPlan& plan);
  // Newest plan of `sender` stamped at or before `latest_step`, or nullptr.
  const NeighbourPlan* newestAtOrBefore(int sender, std::int64_t latest_step) const;
  std::vector<int> senders() const;
  void clear() { plans_.clear(); }

 private:
  int depth_;
  std::map<int, std::vector<NeighbourPlan>> plans_;  // per sender, ascending stamp
};

// p_j(k+s), s = 0..N from a plan stamped k' <= k: the plan's points where k+s <= k'+N,
// extrapolated linearly beyond, (3.8).
PositionTrajectory alignPlan(const NeighbourPlan& plan, std::int64_t k, int horizon);

}  // namespace skein
