// Recording NMPC instances from real runs: every UAV's problem of every control step, offered
// to a uniform sample per kind (Reservoir), with the allocations of each step counted.
#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

#include "bench.hpp"
#include "skein/allocation_counter.hpp"
#include "skein/model/reference.hpp"
#include "skein/safety/safe_controller.hpp"
#include "skein/scenario/scenario_generator.hpp"
#include "skein/eval/simulation.hpp"

namespace skein::bench {

namespace {

// SafetyRows::evaluate's unit (safety_rows.hpp: "in units of 100 m").
constexpr double kSafetyRowUnit_m = 100;
// The sample of every UAV step (of any kind) holds this many times --per-kind.
constexpr int kEveryStepSample = 4;

// A uniform sample of at most `capacity` of the instances offered (reservoir sampling, seeded:
// the same instances every run), so that a kind is sampled over all runs and steps, not where
// it first occurs.
class Reservoir {
 public:
  Reservoir(int capacity, std::uint64_t seed) : capacity_(capacity), rng_(seed) {
    kept_.reserve(static_cast<std::size_t>(capacity));
  }
  // The slot the instance offered (recorded from `source`) goes to, or nullptr when it is
  // passed over.
  Instance* offer(const std::string& source) {
    ++seen_;
    ++seen_by_source_[source];
    if (static_cast<int>(kept_.size()) < capacity_) return &kept_.emplace_back();
    const std::uint64_t j = rng_() % static_cast<std::uint64_t>(seen_);
    return j < static_cast<std::uint64_t>(capacity_) ? &kept_[j] : nullptr;
  }
  std::vector<Instance>& kept() { return kept_; }
  const std::map<std::string, long>& seenBySource() const { return seen_by_source_; }

 private:
  int capacity_;
  std::mt19937_64 rng_;
  long seen_ = 0;
  std::map<std::string, long> seen_by_source_;
  std::vector<Instance> kept_;
};

// Counts the rows of a safe-mode problem and those that bind at the solution of `solver` from
// the warm start.
void countRows(NmpcSolver& solver, SafetyRows& rows, Instance& in) {
  const SafetyProblem& sp = in.safety;
  for (int r = 0; r < sp.num_rows; ++r)
    ++(sp.rows[r].kind == SafetyRow::kPlane ? in.plane_rows : in.circle_rows);
  if (sp.num_rows == 0) return;
  const SolveResult res = solver.solve(in.problem, in.warm, &rows.bind(in.problem, sp));
  if (isFailure(res.status)) return;
  std::array<double, 2 * kMaxHorizon> z{};
  for (int i = 0; i < 2 * solver.horizon(); ++i) z[i] = res.inputs[i / 2][i % 2] / solver.scale()[i];
  std::array<double, kMaxSafetyRows> c{};
  rows.evaluate(z.data(), c.data(), nullptr);
  for (int r = 0; r < sp.num_rows; ++r)
    if (c[r] * kSafetyRowUnit_m >= -kActiveRow_m)
      ++(sp.rows[r].kind == SafetyRow::kPlane ? in.active_plane_rows : in.active_circle_rows);
}

// The kind of UAV `c`'s problem at time t, or "" when it is none of its mode's kinds. Safe mode:
// binding plane rows, else clearance rows, else the sharp turn's saturated steps, else plane
// rows, else straight flight. Paper mode (the kinds of the benchmarks before safe mode): the
// sharp turn's saturated steps; the arrow's obstacle mode, else inter-UAV penalty, else
// straight flight.
std::string kindOf(const Source& src, const Instance& in, const FormationController& c,
                   double turn_rate, double t) {
  const NmpcProblem& pb = in.problem;
  const ControllerParams& p = in.params;
  const bool safe = p.safe();
  if (safe && in.active_plane_rows > 0) return "separation_active";
  if (safe && in.circle_rows > 0) return "clearance";
  if (!safe && !src.sharp && pb.num_obstacles > 0) return "obstacle";
  if (!safe && !src.sharp && pb.num_avoided > 0) return "inter_uav";
  if (src.sharp && turn_rate != 0 &&
      std::abs(c.lastCommand()[1]) >= p.bounds.roll_max_rad - degToRad(0.1))
    return "saturated";
  if (safe && in.plane_rows > 0) return "separation";
  return !src.sharp && turn_rate == 0 && t > 60 ? "straight" : "";  // formed or forming, no turn
}

// Flies a source in `mode` as InProcessSimulation does (every UAV steps k, then every plan of
// step k is delivered), counting the allocations of each step and plan delivery after the
// warm-up, and offers each UAV's problem of each step to its kind's reservoir and to `every`
// (every step, of any kind or none: "other").
void record(const Source& src, AvoidanceMode mode, std::map<std::string, Reservoir>& kinds,
            Reservoir& every, StepAllocations& allocations) {
  Scenario sc = src.scenario;
  sc.controller.avoidance = mode;
  const std::string bad = validate(sc.controller);
  if (!bad.empty()) throw std::invalid_argument(src.name + ": " + bad);
  std::vector<std::unique_ptr<UavAgentCore>> uavs = makeUavs(sc, sc.delay);
  GroupReferences references(sc);  // as InProcessSimulation: each group its window
  const ObstacleSchedule obstacles(sc.obstacles, src.obstacle_updates);
  NmpcSolver checker(sc.controller, sc.controller.safe() ? kMaxSafetyRows : 0);
  SafetyRows checker_rows(checker);
  Instance in;
  in.source = src.name;
  in.params = sc.controller;
  for (int k = 0; k < sc.steps(); ++k) {
    const double t = static_cast<double>(k) * sc.dt_s;
    const bool counted = k >= kWarmupSteps;
    references.atStep(k);
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      UavAgentCore* uav = uavs[i].get();
      const int group = sc.uavs[i].group;
      long n = 0;
      {
        const AllocationCount count;
        uav->step(k, references.window(group), obstacles.at(k));
        n = count.count();
      }
      if (counted) {
        ++allocations.steps;
        allocations.allocations += n;
      }
      const FormationController& c = uav->controller();
      in.problem = c.lastProblem();
      const auto* safe = dynamic_cast<const SafeFormationController*>(&c);
      in.safety = safe ? safe->lastSafetyProblem() : SafetyProblem{};
      in.warm = c.lastGuess();
      in.plane_rows = in.circle_rows = in.active_plane_rows = in.active_circle_rows = 0;
      if (mode == AvoidanceMode::kSafe) countRows(checker, checker_rows, in);
      in.kind = kindOf(src, in, c, references.reference(group).turnRateAt(t), t);
      for (int s = 0; s < sc.controller.horizon; ++s) in.cold[s] = in.problem.last_command;
      if (Instance* slot = every.offer(src.name)) {
        *slot = in;
        if (in.kind.empty()) slot->kind = "other";
      }
      if (in.kind.empty()) continue;
      if (Instance* slot = kinds.at(in.kind).offer(src.name)) *slot = in;
    }
    exchangePlansCounting(uavs, [&](long n) {
      if (!counted) return;
      ++allocations.plans;
      allocations.plan_allocations += n;
    });
  }
}

std::string fileText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream text;
  text << f.rdbuf();
  return text.str();
}

}  // namespace

const std::vector<std::string>& kindsOf(AvoidanceMode m) {
  return m == AvoidanceMode::kSafe ? kSafeKinds : kPaperKinds;
}

Recording recordAll(const std::vector<Source>& sources, AvoidanceMode mode, int per_kind) {
  std::map<std::string, Reservoir> kinds;
  const auto& names = kindsOf(mode);
  for (std::size_t i = 0; i < names.size(); ++i) kinds.emplace(names[i], Reservoir(per_kind, 1 + i));
  Reservoir every(kEveryStepSample * per_kind, 99);
  Recording out;
  for (const Source& src : sources) record(src, mode, kinds, every, out.allocations);
  out.every_step = std::move(every.kept());
  for (const std::string& kind : names) {
    out.seen[kind] = kinds.at(kind).seenBySource();
    for (Instance& in : kinds.at(kind).kept()) out.instances.push_back(std::move(in));
  }
  return out;
}

std::vector<Source> loadSources(const std::string& dir, const std::vector<std::uint64_t>& seeds,
                                int generated_uavs, std::uint64_t generated_seed, bool tiny) {
  const std::string arrow_path = dir + "/paper_arrow.yaml";
  std::vector<Source> out;
  out.push_back({"paper_arrow", loadScenario(arrow_path), false});
  out.push_back({"paper_sharp_turn", loadScenario(dir + "/paper_sharp_turn.yaml"), true});
  for (const std::uint64_t seed : seeds) {
    Source s{"paper_arrow_r" + std::to_string(seed), out[0].scenario, false};
    const auto states = drawInitialStates(s.scenario, seed);
    for (std::size_t i = 0; i < states.size(); ++i) s.scenario.uavs[i].initial = states[i];
    out.push_back(std::move(s));
  }
  if (generated_uavs > 0) {
    GeneratorOptions opt;
    opt.uavs = generated_uavs;
    opt.seed = generated_seed;
    out.push_back({"v" + std::to_string(generated_uavs) + "_s" + std::to_string(generated_seed),
                   generateScenario(fileText(arrow_path), arrow_path, opt).scenario, false});
  }
  if (tiny)
    for (Source& s : out) s.scenario.duration_s = s.sharp ? 120 : 60;
  return out;
}

std::vector<Source> familySources(const std::string& dir, Family family,
                                  const std::vector<std::uint64_t>& seeds, bool tiny) {
  const std::string path = dir + "/paper_arrow.yaml";
  const Scenario arrow = loadScenario(path);
  const std::string text = fileText(path);
  std::vector<Source> out;
  for (const std::uint64_t seed : seeds) {
    const FamilyDraw d = drawFamily(arrow, family, seed);
    // The file skein-sweep flies (the starts rounded as written), read back.
    const std::string name = std::string(toString(family)) + "_s" + std::to_string(seed);
    Source s{name, parseScenario(familyScenarioYaml(text, path, d), name + ".yaml"), false, {}};
    if (d.map_update) s.obstacle_updates.push_back(*d.map_update);
    if (tiny) s.scenario.duration_s = 60;
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Source> windSources(const std::string& dir, const std::vector<std::uint64_t>& seeds, bool tiny) {
  Scenario arrow = loadScenario(dir + "/paper_arrow.yaml");
  arrow.disturbance = parseDisturbanceSection(kBenchWind, arrow.seed, "skein-bench wind");
  arrow.delay = DelayModelParams{};  // degraded.xml's link
  arrow.delay.latency_ms = 1000;
  arrow.delay.jitter_ms = 300;
  arrow.delay.burst_loss = 0.2;
  arrow.delay.burst_s = 2;
  std::vector<Source> out;
  for (const std::uint64_t seed : seeds) {
    Source s{"wind_degraded_r" + std::to_string(seed), arrow, false, {}};
    const auto states = drawInitialStates(s.scenario, seed);
    for (std::size_t i = 0; i < states.size(); ++i) s.scenario.uavs[i].initial = states[i];
    if (tiny) s.scenario.duration_s = 60;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace skein::bench
