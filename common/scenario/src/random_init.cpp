// The seeded, platform-independent draw of random initial states (--random-init).
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "skein/controller/obstacle_penalty.hpp"
#include "skein/model/range.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/safety/start_feasibility.hpp"
#include "uniform_draw.hpp"

namespace skein {

namespace {

using uniform_draw::uniform;

}  // namespace

// The UAVs are identical, so which drawn state flies to which slot is a choice: pairwise swaps
// until no swap lowers the sum of squared distances to the slots at t = 0. For that optimum no
// two straight ways to the slots cross, so form-up does not start with head-on conflicts that
// a 400 m protection zone (2 d_D) cannot resolve at 200 m/s.
void assignToSlots(const Scenario& scenario, std::vector<VehicleState>& states) {
  std::vector<Position> slots;  // each in its group's frame at t = 0
  for (const UavSpec& u : scenario.uavs)
    slots.push_back(slotPosition(ReferenceTrajectory(scenario.referenceOf(u.group)).at(0.0), u.offset));
  auto d2 = [&](std::size_t state, std::size_t slot) {
    return (Position(states[state].x_m, states[state].y_m) - slots[slot]).squaredNorm();
  };
  for (bool improved = true; improved;) {
    improved = false;
    for (std::size_t i = 0; i < states.size(); ++i)
      for (std::size_t j = i + 1; j < states.size(); ++j)
        if (scenario.uavs[i].group == scenario.uavs[j].group &&  // a state drawn in its group's box
            d2(j, i) + d2(i, j) < d2(i, i) + d2(j, j) - 1e-6) {
          std::swap(states[i], states[j]);
          improved = true;
        }
  }
}

namespace {

// One attempt's candidate, in the box about `ref`'s start (the UAV's group's). Always four
// draws, in this order, so a seed gives one sequence.
VehicleState drawCandidate(const Scenario& scenario, const ReferenceDefinition& ref,
                           std::mt19937_64& rng) {
  const RandomInitParams& ri = scenario.random_init;
  const InputBounds& b = scenario.controller.bounds;
  const double fx = std::sin(ref.heading_rad), fy = std::cos(ref.heading_rad);  // forward
  const double rx = std::cos(ref.heading_rad), ry = -std::sin(ref.heading_rad);  // right
  const double spread = degToRad(ri.heading_spread_deg);
  const double along = uniform(rng, -ri.behind_m, ri.ahead_m);
  const double across = uniform(rng, -ri.half_width_m, ri.half_width_m);
  const double dpsi = uniform(rng, -spread, spread);
  const double v = uniform(rng, ri.speed_min_mps, ri.speed_max_mps);
  VehicleState s;
  s.x_m = ref.x_m + along * fx + across * rx;
  s.y_m = ref.y_m + along * fy + across * ry;
  s.heading_rad = ref.heading_rad + dpsi;
  s.speed_mps = std::clamp(v, b.speed_min_mps, b.speed_max_mps);
  s.roll_rad = 0;
  return s;
}

// The cheap checks: min_sep from every UAV placed so far, clear of every obstacle. A rejection
// is counted in `st`.
bool passesCheapChecks(const Scenario& scenario, const VehicleState& s,
                       const std::vector<VehicleState>& placed, double min_sep,
                       InitialStateDraw& st) {
  for (const VehicleState& o : placed) {
    if (std::hypot(s.x_m - o.x_m, s.y_m - o.y_m) < min_sep) {
      ++st.rejected_separation;
      return false;
    }
  }
  const Position pos(s.x_m, s.y_m);
  for (const Obstacle& o : scenario.obstacles) {
    // Not already in avoidance mode either: a start inside l_D heading at an obstacle
    // may be impossible to fly out of (turn radius ~4 km at 150 m/s and 30 deg of roll).
    if (obstacleClearance(pos, o) < scenario.random_init.min_obstacle_clearance_m ||
        obstaclePenaltyActive(pos, s.heading_rad, o, scenario.controller.obstacle)) {
      ++st.rejected_obstacle;
      return false;
    }
  }
  return true;
}

ScenarioError placementFailure(const Scenario& scenario, std::size_t i, std::uint64_t seed,
                               double min_sep) {
  const RandomInitParams& ri = scenario.random_init;
  return ScenarioError(
      scenario.source_file + ": random_init: could not place uavs[" + std::to_string(i) +
      "] (id " + std::to_string(scenario.uavs[i].id) + ") after " +
      std::to_string(ri.max_attempts) + " attempts (seed " + std::to_string(seed) +
      "): the box (behind_m " + formatNumber(ri.behind_m) + ", ahead_m " +
      formatNumber(ri.ahead_m) + ", half_width_m " + formatNumber(ri.half_width_m) +
      ") is too small for " + std::to_string(scenario.uavs.size()) + " UAVs " +
      formatNumber(min_sep) + " m apart, at least " + formatNumber(ri.min_obstacle_clearance_m) +
      " m outside every obstacle and in no unavoidable conflict");
}
}  // namespace

FeasibilityOptions loaderFeasibilityOptions() { return FeasibilityOptions{}; }

FeasibilityOptions drawFeasibilityOptions() {
  FeasibilityOptions o;
  o.separation_margin_m = 10;
  o.clearance_margin_m = 10;
  return o;
}

std::vector<VehicleState> drawInitialStates(const Scenario& scenario, std::uint64_t seed,
                                            InitialStateDraw* stats, StartScreening screening) {
  InitialStateDraw st;
  const RandomInitParams& ri = scenario.random_init;
  const StartFeasibility feasibility(scenario.obstacles, scenario.controller,
                                     drawFeasibilityOptions());
  std::vector<EscapeSet> escapes;  // of the UAVs placed so far
  escapes.reserve(scenario.uavs.size());
  const double min_sep = 2 * scenario.controller.inter_uav.protection_radius_m;

  std::mt19937_64 rng(seed);
  std::vector<VehicleState> out;
  out.reserve(scenario.uavs.size());
  for (std::size_t i = 0; i < scenario.uavs.size(); ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < ri.max_attempts && !placed; ++attempt) {
      const VehicleState s = drawCandidate(scenario, scenario.referenceOf(scenario.uavs[i].group), rng);
      bool ok = passesCheapChecks(scenario, s, out, min_sep, st);
      // Last, as it is the costly one: no unavoidable conflict with an obstacle or with a UAV
      // placed before (a candidate that fails is redrawn, from the same sequence of draws).
      if (ok && screening == StartScreening::kFeasibilityTest) {
        EscapeSet e = feasibility.escapes(s);
        ok = !feasibility.obstacleConflict(e);
        for (std::size_t j = 0; ok && j < escapes.size(); ++j)
          ok = !feasibility.pairConflict(escapes[j], e);
        if (ok) escapes.push_back(std::move(e));
        else ++st.rejected_infeasible;
      }
      if (ok) {
        out.push_back(s);
        placed = true;
      }
    }
    if (!placed) throw placementFailure(scenario, i, seed, min_sep);
  }
  assignToSlots(scenario, out);
  if (stats != nullptr) *stats = st;
  return out;
}

}  // namespace skein
