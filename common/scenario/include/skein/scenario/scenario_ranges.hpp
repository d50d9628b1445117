#pragma once
// The range of every scenario key outside the controller's table (params_table.hpp), and why.
// The loader reads each value against its entry here, the --qos reader reads the delay model's
// skein.delay.* properties against the same delay entries, and docs/scenarios.md's table of
// scenario ranges is printed from this list (ScenarioRanges.ReadmeListsTheTable).
#include <cstddef>
#include <string>

#include "skein/controller/delay_model.hpp"
#include "skein/model/range.hpp"

namespace skein {

struct ScenarioKeyRange {
  const char* key;   // "uavs[].initial.x_m": [] stands for every element of the list
  const char* unit;
  Range range;       // in the file's unit
  const char* rule;  // when the range depends on other keys: docs/scenarios.md's text for it, else null
  const char* why;
};

// Positions, offsets and distances of a scenario: within 1000 km of the origin.
inline constexpr double kMaxCoordinateM = 1e6;
// Two UAVs closer than this many collision radii (2 d_M, the summary's collision distance) collide.
inline constexpr double kCollisionRadii = 2;
// A moving obstacle's speed bound: fast traffic, well above any UAV's speed bound.
inline constexpr double kMaxObstacleSpeedMps = 300;
// Formations flown at once, each about its own reference (the head-on groups): the scenario's
// `reference` is group 0's, each entry of `groups` adds one (the Mission's MAX_GROUPS).
inline constexpr int kMaxFormationGroups = 8;
// A scenario name travels in the Mission's string<64> (idl/skein.idl) and into summary.json.
inline constexpr std::size_t kMaxNameBytes = 64;

namespace scenario_ranges_detail {
inline constexpr Range kCoordinate = Range::closed(-kMaxCoordinateM, kMaxCoordinateM);
inline constexpr Range kHeading = Range::closed(-360, 360);
inline constexpr const char* kWhyCoordinate =
    "a flat local frame (2.2): 1000 km out, the Earth's curvature is 78 km off it; 1e300 flew `inf`";
inline constexpr const char* kWhyHeading = "a bearing: more than one turn either way is a typo";
inline constexpr const char* kWhyExtent = "within one scenario's extent";
inline constexpr const char* kWhyTime = "longer than any run can be (duration_s)";
inline constexpr const char* kWhyObstacleSpeed =
    "other traffic or a weather cell at constant velocity; above 300 m/s no UAV can keep clear";
inline constexpr const char* kWhyDelay =
    "the plan reader keeps max_steps + 2 plans; the same bounds hold in the --qos file";
}  // namespace scenario_ranges_detail

inline constexpr ScenarioKeyRange kScenarioRanges[] = {
    {"name", "", Range::any(), "UTF-8, 1 to 64 bytes",
     "it travels in the Mission's string<64> and into summary.json"},
    {"seed", "", Range::any(), "[0, 18446744073709551615]", "any 64-bit seed"},
    {"duration_s", "s", Range::positive(), "> 0, whole periods of dt_s, periods × UAVs ≤ 2000000",
     "every record of a run is held until it ends"},
    {"reference.x_m", "m", scenario_ranges_detail::kCoordinate, nullptr,
     scenario_ranges_detail::kWhyCoordinate},
    {"reference.y_m", "m", scenario_ranges_detail::kCoordinate, nullptr,
     scenario_ranges_detail::kWhyCoordinate},
    {"reference.heading_deg", "deg", scenario_ranges_detail::kHeading, nullptr,
     scenario_ranges_detail::kWhyHeading},
    {"reference.speed_mps", "m/s", Range::positive(), "[speed_min_mps, speed_max_mps]",
     "the controller's speed bounds"},
    {"reference.turns[].from_s", "s", Range::closed(0, 1e8), nullptr, scenario_ranges_detail::kWhyTime},
    {"reference.turns[].to_s", "s", Range::atMost(1e8), "(from_s, 100000000]; turns do not overlap",
     scenario_ranges_detail::kWhyTime},
    {"reference.turns[].rate_radps", "rad/s", Range::closed(-1, 1), nullptr,
     "1 rad/s at 100 m/s is a 10 g turn: no UAV follows a faster reference"},
    {"obstacles[].x_m", "m", scenario_ranges_detail::kCoordinate, nullptr,
     scenario_ranges_detail::kWhyCoordinate},
    {"obstacles[].y_m", "m", scenario_ranges_detail::kCoordinate, nullptr,
     scenario_ranges_detail::kWhyCoordinate},
    {"obstacles[].radius_m", "m", Range::leftOpen(0, 1e5), nullptr, scenario_ranges_detail::kWhyExtent},
    {"obstacles[].vx_mps", "m/s", Range::closed(-kMaxObstacleSpeedMps, kMaxObstacleSpeedMps),
     "[-300, 300], default 0; speed hypot(vx_mps, vy_mps) ≤ 300", scenario_ranges_detail::kWhyObstacleSpeed},
    {"obstacles[].vy_mps", "m/s", Range::closed(-kMaxObstacleSpeedMps, kMaxObstacleSpeedMps),
     "[-300, 300], default 0; speed hypot(vx_mps, vy_mps) ≤ 300", scenario_ranges_detail::kWhyObstacleSpeed},
    {"uavs[].id", "", Range::nonNegative(), "≥ 0 (an int), unique", "the UAV's name on every topic"},
    {"uavs[].group", "", Range::closed(0, kMaxFormationGroups - 1),
     "0 (default: `reference`) to the number of `groups` entries (at most 7)",
     "the formation whose reference the slot is in; slots of one group ≥ 2 collision_radius_m apart"},
    {"uavs[].offset_m", "m", scenario_ranges_detail::kCoordinate,
     "each of [right, forward] in [-1000000, 1000000]; slots ≥ 2 collision_radius_m apart",
     "two UAVs in slots closer than 2 d_M collide once in formation"},
    {"uavs[].initial.x_m", "m", scenario_ranges_detail::kCoordinate,
     "[-1000000, 1000000]; starts ≥ 2 collision_radius_m apart, outside every obstacle",
     "closer is a collision at step 0"},
    {"uavs[].initial.y_m", "m", scenario_ranges_detail::kCoordinate, nullptr,
     scenario_ranges_detail::kWhyCoordinate},
    {"uavs[].initial.heading_deg", "deg", scenario_ranges_detail::kHeading, nullptr,
     scenario_ranges_detail::kWhyHeading},
    {"uavs[].initial.speed_mps", "m/s", Range::positive(), "[speed_min_mps, speed_max_mps]",
     "the controller's speed bounds"},
    {"uavs[].initial.roll_deg", "deg", Range::any(), "[-roll_max_deg, roll_max_deg]",
     "the controller's roll bound"},
    {"delay.max_steps", "steps", Range::closed(0, 20), nullptr, scenario_ranges_detail::kWhyDelay},
    {"delay.min_steps", "steps", Range::closed(0, 20), "[0, max_steps]", scenario_ranges_detail::kWhyDelay},
    {"delay.drop_probability", "", Range::closed(0, 1), nullptr, "a probability"},
    {"delay.seed", "", Range::any(), "[0, 18446744073709551615]", "any 64-bit seed"},
    {"delay.latency_ms", "ms", linkKeyRange("latency_ms"), nullptr,
     "one-way latency of a plan; its age at most 21 steps (the plan stores' depth)"},
    {"delay.jitter_ms", "ms", linkKeyRange("jitter_ms"), "[0, latency_ms]",
     "latency uniform in latency_ms ± jitter_ms, never negative"},
    {"delay.burst_loss", "", linkKeyRange("burst_loss"), "[0, 0.9], ≤ b / (b + 1) with b = burst_s / dt_s",
     "share of steps a link spends in its bad state (Gilbert–Elliott); good spells last a step at least"},
    {"delay.burst_s", "s", linkKeyRange("burst_s"), "> 0 with burst_loss > 0",
     "mean length of a bad spell, in which every plan is lost"},
    {"delay.outage_every_s", "s", linkKeyRange("outage_every_s"), nullptr,
     "each link is down once in every window this long (0: never)"},
    {"delay.outage_s", "s", linkKeyRange("outage_s"), "[0, outage_every_s]", "length of each outage"},
    {"delay.range_half_loss_m", "m", linkKeyRange("range_half_loss_m"), nullptr,
     "range at which half of the plans are lost (0: no loss with range)"},
    {"delay.range_width_m", "m", linkKeyRange("range_width_m"), "> 0 with range_half_loss_m > 0",
     "width of the logistic rise of the loss with range"},
    {"disturbance.wind_mps", "m/s", Range::closed(0, 50), nullptr,
     "the mean wind over the ground; winds aloft rarely blow harder"},
    {"disturbance.wind_from_deg", "deg", Range::closed(0, 360), nullptr,
     "where the wind blows from, clockwise from north (as weather reports give it)"},
    {"disturbance.position_noise_m", "m", Range::closed(0, 100), nullptr,
     "standard deviation of each measured coordinate (GNSS: a few metres)"},
    {"disturbance.heading_noise_deg", "deg", Range::closed(0, 20), nullptr,
     "standard deviation of the measured heading"},
    {"disturbance.speed_noise_mps", "m/s", Range::closed(0, 20), nullptr,
     "standard deviation of the measured airspeed"},
    {"disturbance.tau_v_s", "s", Range::closed(0, 60), "0 (the model's speed_lag_s) or (0, 60]",
     "the plant's own speed lag; the controller keeps the model's"},
    {"disturbance.tau_gamma_s", "s", Range::closed(0, 10), "0 (the model's roll_lag_s) or (0, 10]",
     "the plant's own roll lag; the controller keeps the model's"},
    {"disturbance.seed", "", Range::any(), "[0, 18446744073709551615], default the scenario's seed",
     "any 64-bit seed; each UAV's draws also take its id"},
    {"formation_tolerance_m", "m", Range::leftOpen(0, 1e4), nullptr, scenario_ranges_detail::kWhyExtent},
    {"formation_hold_s", "s", Range::leftOpen(0, 1e8), nullptr, scenario_ranges_detail::kWhyTime},
    {"random_init.behind_m", "m", scenario_ranges_detail::kCoordinate, nullptr,
     scenario_ranges_detail::kWhyCoordinate},
    {"random_init.ahead_m", "m", scenario_ranges_detail::kCoordinate, "[-behind_m, 1000000]",
     scenario_ranges_detail::kWhyCoordinate},
    {"random_init.half_width_m", "m", Range::closed(0, kMaxCoordinateM), nullptr,
     scenario_ranges_detail::kWhyCoordinate},
    {"random_init.heading_spread_deg", "deg", Range::closed(0, 180), nullptr,
     "a spread around the reference heading: 180 is every heading"},
    {"random_init.speed_min_mps", "m/s", Range::leftOpen(0, 500), nullptr,
     "as controller.bounds.speed_min_mps"},
    {"random_init.speed_max_mps", "m/s", Range::atMost(500), "[speed_min_mps, 500]",
     "as controller.bounds.speed_max_mps"},
    {"random_init.min_obstacle_clearance_m", "m", Range::closed(0, kMaxCoordinateM), nullptr,
     scenario_ranges_detail::kWhyExtent},
    {"random_init.max_attempts", "", Range::closed(1, 1e8), nullptr, "a bound that still ends the draw"},
};

// The upper bound of `key`'s range, at compile time (static_asserts against other constants).
constexpr double scenarioRangeHi(const char* key) {
  for (const ScenarioKeyRange& k : kScenarioRanges) {
    std::size_t i = 0;
    while (k.key[i] != '\0' && k.key[i] == key[i]) ++i;
    if (k.key[i] == '\0' && key[i] == '\0') return k.range.hi;
  }
  return 0;
}

// The range of `key` (as listed, "uavs[].initial.x_m"); std::logic_error for a key not listed.
const Range& scenarioRange(const char* key);

// docs/scenarios.md's table of the scenario keys' ranges (markdown rows with a header).
std::string scenarioRangeTable();

// Whether `text` is well-formed UTF-8 (no overlong forms, no surrogates, at most U+10FFFF).
bool isValidUtf8(const std::string& text);

}  // namespace skein
