#pragma once
// skein-bench's parts (bench_main.cpp runs them in order): recording NMPC instances from real
// runs (bench_record.cpp), solving them with each solver variant and summarising the times and
// allocations (bench_solve.cpp), and the printed tables (bench_tables.cpp).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/safety/safety_rows.hpp"
#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_families.hpp"
#include "skein/uav/uav.hpp"

namespace skein::bench {

// The instance kinds of each mode, in the order of bench.json and the tables.
inline const std::vector<std::string> kPaperKinds{"straight", "obstacle", "inter_uav", "saturated"};
inline const std::vector<std::string> kSafeKinds{"separation_active", "separation", "clearance",
                                                 "saturated", "straight"};
const std::vector<std::string>& kindsOf(AvoidanceMode m);

// A safety row binds at a solution when it is within this of its bound (or violated).
constexpr double kActiveRow_m = 0.1;
// Control steps before the allocations per step are counted (the plan stores' rings fill).
constexpr int kWarmupSteps = 20;

struct Instance {
  std::string kind;    // one of kindsOf(params.avoidance); "other" in the sample of every step
  std::string source;  // Source::name of the run it was recorded from
  ControllerParams params;
  NmpcProblem problem;
  SafetyProblem safety;  // safe mode's rows (none in paper mode)
  InputSequence warm{};
  InputSequence cold{};
  // Safe mode: the problem's rows, and those that bind at the default solve's solution.
  int plane_rows = 0, circle_rows = 0, active_plane_rows = 0, active_circle_rows = 0;
};

// A run the instances are recorded from (in each mode).
struct Source {
  std::string name;  // paper_arrow, paper_sharp_turn, paper_arrow_r<seed>, v<N>_s<seed>, <family>_s<seed>
  Scenario scenario;
  bool sharp = false;  // the sharp turn's kinds (saturated steps) rather than the arrow's
  std::vector<ObstacleUpdate> obstacle_updates;  // a family's map change (popup), as flown
};

// Allocations of the control steps counted (after kWarmupSteps) of one mode's runs.
struct StepAllocations {
  long steps = 0, allocations = 0;            // UavAgentCore::step
  long plans = 0, plan_allocations = 0;       // receivePlan between the steps
};

// What the runs of one mode gave: the kept instances, by kind in kindsOf(mode)'s order, the UAV
// steps of each kind per source (candidates, kept or not), and the allocations per step.
struct Recording {
  std::vector<Instance> instances;
  std::vector<Instance> every_step;  // a uniform sample of every UAV step, of any kind
  std::map<std::string, std::map<std::string, long>> seen;  // kind -> source -> UAV steps
  StepAllocations allocations;
};

// Records every source in `mode`: per kind a uniform sample of at most `per_kind` instances.
Recording recordAll(const std::vector<Source>& sources, AvoidanceMode mode, int per_kind);

// The runs recorded from: the paper's two scenarios, `seeds` draws of paper_arrow's
// --random-init, and a generated V of `generated_uavs` (0: none) with `generated_seed`.
std::vector<Source> loadSources(const std::string& dir, const std::vector<std::uint64_t>& seeds,
                                int generated_uavs, std::uint64_t generated_seed, bool tiny);
// The worlds of one sweep family (scenario_families.hpp) drawn from paper_arrow for `seeds`.
// paper_arrow's random starts `seeds` in wind (kBenchWind) over degraded.xml's link (issue 28).
inline constexpr const char* kBenchWind =
    "{wind_mps: 15, wind_from_deg: 225, turbulence: moderate, position_noise_m: 2}";
std::vector<Source> windSources(const std::string& dir, const std::vector<std::uint64_t>& seeds, bool tiny);
std::vector<Source> familySources(const std::string& dir, Family family,
                                  const std::vector<std::uint64_t>& seeds, bool tiny);
// Safe mode on the families' worlds: per family the default solver over a uniform sample of
// every UAV step of its sources, and the allocations of their control steps (bench.json's
// safe.families).
void describeFamilies(const std::string& dir, const std::vector<std::uint64_t>& seeds, int per_kind,
                      int repeats, bool tiny, nlohmann::json& out);

struct Variant {
  std::string name;
  bool analytic = true;
  bool warm = true;
  SolverBackend backend = SolverBackend::kSlsqp;
};

// The variant of that name: default, finite_difference, cold_start or ipopt.
const Variant& variant(const std::string& name);

// One instance's fastest solve of the repeats, and the least thread CPU time of a repeat (what
// the solve costs without the time this thread waited for a core: the machine is shared).
struct Timed {
  SolveResult result;
  double cpu_us = 0;
};

// Solves every instance with every variant, interleaved (instance by instance, repeat by repeat,
// variant by variant), so that the ratios between variants do not depend on how fast this VM
// happens to be during one variant's pass. Per instance the fastest of `repeats` counts.
// Returns [variant][instance].
std::vector<std::vector<Timed>> solveAll(const std::vector<Instance>& instances,
                                         const std::vector<Variant>& variants, int repeats);

// The cost of each result (NaN for a failure): what the other variants are compared with.
std::vector<double> costsOf(const std::vector<Timed>& results);

// The figures of one variant's results over the instances whose kind is `kind` (all when
// empty); costs relative to reference_costs (none when null).
nlohmann::json summarise(const std::vector<Instance>& instances, const std::vector<Timed>& results,
                         const std::vector<double>* reference_costs, const std::string& kind = "");

// Per kind: instances recorded (and from which source), solve figures of `results`, and in
// safe mode the rows (p50 / max per instance, all and binding).
void describeKinds(const std::vector<Instance>& instances, const std::vector<Timed>& results,
                   AvoidanceMode mode, nlohmann::json& out);

// The default solver over the uniform sample of every UAV step: "solve_every_step", and the
// kinds in that sample, "every_step_kinds".
void describeEveryStep(const Recording& run, int repeats, nlohmann::json& out);

// The figures of allocations per step (bench.json "allocations_per_step").
nlohmann::json allocationFigures(const StepAllocations& a);

// Heap allocations over `solves` steady-state solves of the instances (one solver, sized once).
long countAllocations(const std::vector<Instance>& instances, int solves);

// One table row of solve figures.
void printRow(const char* name, const nlohmann::json& s, const std::string& extra);

// The operating system, CPU and cores, for bench.json and the tables.
std::string machineName();

// The tables printed at the end of a run (the DDS ones: formatE2e).
void printTables(const nlohmann::json& bench, int alloc_solves);

// The scale curve as a gnuplot table beside `out` (deploy/bench.sh draws it): n, then steps/s
// and CPU seconds per step of every (plan exchange, discovery) pair ("nan" where a run did not
// complete or was not made). Nothing when bench.json has no scale rows.
void writeScaleTable(const nlohmann::json& bench, const std::string& out);

}  // namespace skein::bench
