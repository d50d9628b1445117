// skein-bench: the performance figures of the project, measured in one run.
//  1. Records real NMPC instances, in both avoidance modes, from paper_arrow, paper_sharp_turn,
//     a few --random-init draws of paper_arrow and a generated V of N = 20 (Source): in safe
//     mode (the default) instances with separating-plane rows that bind at the solution, with
//     only inactive plane rows, with obstacle-clearance rows, and without rows; in paper mode
//     straight flight, obstacle mode, inter-UAV penalty and the sharp turn's saturated steps.
//     A uniform sample of each kind over all runs (Reservoir) is kept.
//  2. Solves each: safe mode with the default solver (SLSQP, analytic gradients, warm start);
//     paper mode with the default, SLSQP with finite differences, SLSQP without warm start and
//     IPOPT (which has no safety rows): solve time p50/p99, evaluations, cost against the default.
//  3. Counts heap allocations across 1000 steady-state solves (skein_allocation_counter) and
//     across every control step of the recorded runs after a warm-up (UavAgentCore::step; the
//     plans received between steps, receivePlan, apart).
//  4. End to end (--e2e): wall time of skein-sim, of the lockstep DDS run with 5 agents, and
//     DDS runs with N agents from a generated scenario.
// Timings are noisy: this is a benchmark, never a test. Writes bench.json (--out).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/allocation_counter.hpp"
#include "skein/exit_codes.hpp"
#include "skein/percentile.hpp"
#include "skein/reference.hpp"
#include "skein/run_output.hpp"
#include "skein/scenario.hpp"
#include "skein/scenario_generator.hpp"
#include "skein/simulation.hpp"
#include "skein/uav.hpp"
#include "bench_e2e.hpp"

namespace fs = std::filesystem;
using namespace skein;

namespace {

// The instance kinds of each mode, in the order of bench.json and the tables.
const std::vector<std::string> kPaperKinds{"straight", "obstacle", "inter_uav", "saturated"};
const std::vector<std::string> kSafeKinds{"separation_active", "separation", "clearance",
                                          "saturated", "straight"};
const std::vector<std::string>& kindsOf(AvoidanceMode m) {
  return m == AvoidanceMode::kSafe ? kSafeKinds : kPaperKinds;
}

// A safety row binds at a solution when it is within this of its bound (or violated).
constexpr double kActiveRow_m = 0.1;
// evaluateSafetyRows' unit (nmpc.hpp: "in units of 100 m").
constexpr double kSafetyRowUnit_m = 100;
// The sample of every UAV step (of any kind) holds this many times --per-kind.
constexpr int kEveryStepSample = 4;
// Control steps before the allocations per step are counted (the plan stores' rings fill).
constexpr int kWarmupSteps = 20;

struct Instance {
  std::string kind;    // one of kindsOf(params.avoidance); "other" in the sample of every step
  std::string source;  // Source::name of the run it was recorded from
  ControllerParams params;
  NmpcProblem problem;
  InputSequence warm{};
  InputSequence cold{};
  // Safe mode: the problem's rows, and those that bind at the default solve's solution.
  int plane_rows = 0, circle_rows = 0, active_plane_rows = 0, active_circle_rows = 0;
};

// A run the instances are recorded from (in each mode).
struct Source {
  std::string name;  // paper_arrow, paper_sharp_turn, paper_arrow_r<seed>, v<N>_s<seed>
  Scenario scenario;
  bool sharp = false;  // the sharp turn's kinds (saturated steps) rather than the arrow's
};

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

// Allocations of the control steps counted (after kWarmupSteps) of one mode's runs.
struct StepAllocations {
  long steps = 0, allocations = 0;            // UavAgentCore::step
  long plans = 0, plan_allocations = 0;       // receivePlan between the steps
};

// Counts the rows of a safe-mode problem and those that bind at the solution of `solver` from
// the warm start.
void countRows(NmpcSolver& solver, Instance& in) {
  const NmpcProblem& pb = in.problem;
  for (int r = 0; r < pb.num_safety_rows; ++r)
    ++(pb.safety_rows[r].kind == SafetyRow::kPlane ? in.plane_rows : in.circle_rows);
  if (pb.num_safety_rows == 0) return;
  const SolveResult res = solver.solve(pb, in.warm);
  if (isFailure(res.status)) return;
  std::array<double, 2 * kMaxHorizon> z{};
  for (int i = 0; i < 2 * solver.horizon(); ++i) z[i] = res.inputs[i / 2][i % 2] / solver.scale()[i];
  std::array<double, kMaxSafetyRows> c{};
  solver.evaluateSafetyRows(pb, z.data(), c.data(), nullptr);
  for (int r = 0; r < pb.num_safety_rows; ++r)
    if (c[r] * kSafetyRowUnit_m >= -kActiveRow_m)
      ++(pb.safety_rows[r].kind == SafetyRow::kPlane ? in.active_plane_rows : in.active_circle_rows);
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
  const ReferenceTrajectory ref(sc.reference);
  std::vector<ReferencePoint> window;
  NmpcSolver checker(sc.controller);
  Instance in;
  in.source = src.name;
  in.params = sc.controller;
  for (int k = 0; k < sc.steps(); ++k) {
    const double t = static_cast<double>(k) * sc.dt_s;
    const bool counted = k >= kWarmupSteps;
    ref.window(k, sc.horizon, sc.dt_s, window);
    for (auto& uav : uavs) {
      long n = 0;
      {
        const AllocationCount count;
        uav->step(k, window, sc.obstacles);
        n = count.count();
      }
      if (counted) {
        ++allocations.steps;
        allocations.allocations += n;
      }
      const FormationController& c = uav->controller();
      in.problem = c.lastProblem();
      in.warm = c.lastGuess();
      in.plane_rows = in.circle_rows = in.active_plane_rows = in.active_circle_rows = 0;
      if (mode == AvoidanceMode::kSafe) countRows(checker, in);
      in.kind = kindOf(src, in, c, ref.turnRateAt(t), t);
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

// What the runs of one mode gave: the kept instances, by kind in kindsOf(mode)'s order, the UAV
// steps of each kind per source (candidates, kept or not), and the allocations per step.
struct Recording {
  std::vector<Instance> instances;
  std::vector<Instance> every_step;  // a uniform sample of every UAV step, of any kind
  std::map<std::string, std::map<std::string, long>> seen;  // kind -> source -> UAV steps
  StepAllocations allocations;
};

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

struct Variant {
  std::string name;
  bool analytic = true;
  bool warm = true;
  SolverBackend backend = SolverBackend::kSlsqp;
};

// The variants compared (bench.json "solve"), in their order there.
const Variant kVariants[] = {{"default", true, true, SolverBackend::kSlsqp},
                             {"finite_difference", false, true, SolverBackend::kSlsqp},
                             {"cold_start", true, false, SolverBackend::kSlsqp},
                             {"ipopt", true, true, SolverBackend::kIpopt}};
const Variant& variant(const std::string& name) {
  for (const Variant& v : kVariants)
    if (v.name == name) return v;
  throw std::invalid_argument("no solver variant '" + name + "'");
}

// One instance's fastest solve of the repeats, and the least thread CPU time of a repeat (what
// the solve costs without the time this thread waited for a core: the machine is shared).
struct Timed {
  SolveResult result;
  double cpu_us = 0;
};

double threadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

// Solves every instance with every variant, interleaved (instance by instance, repeat by repeat,
// variant by variant), so that the ratios between variants do not depend on how fast this VM
// happens to be during one variant's pass. Per instance the fastest of `repeats` counts.
// Returns [variant][instance].
std::vector<std::vector<Timed>> solveAll(const std::vector<Instance>& instances,
                                         const std::vector<Variant>& variants, int repeats) {
  const std::size_t nv = variants.size();
  std::vector<std::vector<Timed>> best(nv, std::vector<Timed>(instances.size()));
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const Instance& in = instances[i];
    std::vector<std::unique_ptr<NmpcSolver>> solvers;
    for (const Variant& v : variants) {
      ControllerParams p = in.params;
      p.solver.analytic_gradients = v.analytic;
      p.solver.backend = v.backend;
      if (v.backend == SolverBackend::kIpopt) p.solver.max_time_s = 1.0;
      solvers.push_back(std::make_unique<NmpcSolver>(p));
    }
    std::vector<double> t_best(nv, 1e300);
    for (std::size_t k = 0; k < nv; ++k) best[k][i].cpu_us = 1e300;
    for (int r = 0; r < repeats; ++r)
      for (std::size_t k = 0; k < nv; ++k) {
        const double cpu0 = threadCpuUs();
        const SolveResult res = solvers[k]->solve(in.problem, variants[k].warm ? in.warm : in.cold);
        best[k][i].cpu_us = std::min(best[k][i].cpu_us, threadCpuUs() - cpu0);
        if (res.solve_us < t_best[k]) {
          t_best[k] = res.solve_us;
          best[k][i].result = res;
        }
      }
  }
  return best;
}

// The cost of each result (NaN for a failure): what the other variants are compared with.
std::vector<double> costsOf(const std::vector<Timed>& results) {
  std::vector<double> c;
  for (const Timed& t : results) c.push_back(isFailure(t.result.status) ? std::nan("") : t.result.cost);
  return c;
}

// The figures of one variant's results over the instances whose kind is `kind` (all when
// empty); costs relative to reference_costs (none when null).
nlohmann::json summarise(const std::vector<Instance>& instances, const std::vector<Timed>& results,
                         const std::vector<double>* reference_costs, const std::string& kind = "") {
  std::vector<double> times, cpu, evals;
  int failures = 0;
  double worst_rel = 0;
  for (std::size_t i = 0; i < instances.size(); ++i) {
    if (!kind.empty() && instances[i].kind != kind) continue;
    const SolveResult& r = results[i].result;
    failures += isFailure(r.status);
    times.push_back(r.solve_us);
    cpu.push_back(results[i].cpu_us);
    evals.push_back(r.evaluations);
    if (!reference_costs) continue;
    const double cost = isFailure(r.status) ? std::nan("") : r.cost, ref = (*reference_costs)[i];
    const double rel = std::abs(cost - ref) / std::max(1.0, std::abs(ref));
    worst_rel = std::isfinite(rel) ? std::max(worst_rel, rel) : 1e300;
  }
  return {{"p50_us", percentile(times, 50).value_or(0)},
          {"p99_us", percentile(times, 99).value_or(0)},
          {"max_us", percentile(times, 100).value_or(0)},
          {"cpu_p50_us", percentile(cpu, 50).value_or(0)},
          {"cpu_p99_us", percentile(cpu, 99).value_or(0)},
          {"iterations_p50", percentile(evals, 50).value_or(0)},
          {"iterations_mean", std::accumulate(evals.begin(), evals.end(), 0.0) /
                                  static_cast<double>(std::max<std::size_t>(1, evals.size()))},
          {"iterations_max", evals.empty() ? 0.0 : *std::max_element(evals.begin(), evals.end())},
          {"cost_rel_diff", worst_rel},
          {"same_optimum", worst_rel <= 1e-3},
          {"failures", failures},
          {"instances", static_cast<int>(times.size())}};
}

// Per kind: instances recorded (and from which source), solve figures of `results`, and in
// safe mode the rows (p50 / max per instance, all and binding).
void describeKinds(const std::vector<Instance>& instances, const std::vector<Timed>& results,
                   AvoidanceMode mode, nlohmann::json& out) {
  for (const std::string& kind : kindsOf(mode)) {
    std::map<std::string, int> by_source;
    std::vector<double> plane, circle, active_plane, active_circle;
    for (const Instance& in : instances) {
      if (in.kind != kind) continue;
      ++by_source[in.source];
      plane.push_back(in.plane_rows);
      circle.push_back(in.circle_rows);
      active_plane.push_back(in.active_plane_rows);
      active_circle.push_back(in.active_circle_rows);
    }
    out["instances_by_kind"][kind] = static_cast<int>(plane.size());
    out["instances_by_source"][kind] = by_source;
    if (plane.empty()) continue;
    out["solve_by_kind"][kind] = summarise(instances, results, nullptr, kind);
    if (mode != AvoidanceMode::kSafe) continue;
    auto stats = [](const std::vector<double>& v) {
      return nlohmann::json{{"p50", percentile(v, 50).value_or(0)}, {"max", percentile(v, 100).value_or(0)}};
    };
    out["rows_by_kind"][kind] = {{"plane", stats(plane)},
                                 {"circle", stats(circle)},
                                 {"active_plane", stats(active_plane)},
                                 {"active_circle", stats(active_circle)}};
  }
}

// The default solver over the uniform sample of every UAV step: "solve_every_step", and the
// kinds in that sample, "every_step_kinds".
void describeEveryStep(const Recording& run, int repeats, nlohmann::json& out) {
  const std::vector<Timed> results = solveAll(run.every_step, {variant("default")}, repeats)[0];
  out["solve_every_step"] = summarise(run.every_step, results, nullptr);
  std::map<std::string, int> kinds;
  for (const Instance& in : run.every_step) ++kinds[in.kind];
  out["every_step_kinds"] = kinds;
}

nlohmann::json allocationFigures(const StepAllocations& a) {
  return {{"steps", a.steps},
          {"allocations", a.allocations},
          {"per_step", static_cast<double>(a.allocations) / static_cast<double>(std::max(1L, a.steps))},
          {"plans_received", a.plans},
          {"per_plan_received",
           static_cast<double>(a.plan_allocations) / static_cast<double>(std::max(1L, a.plans))},
          {"warmup_steps", kWarmupSteps}};
}

long countAllocations(const std::vector<Instance>& instances, int solves) {
  // Steady state: one solver per controller, sized once, then `solves` solves.
  NmpcSolver solver(instances.front().params);
  for (int i = 0; i < 50; ++i) solver.solve(instances[i % instances.size()].problem, instances[i % instances.size()].warm);
  const AllocationCount allocations;
  for (int i = 0; i < solves; ++i) {
    const Instance& in = instances[i % instances.size()];
    solver.solve(in.problem, in.warm);
  }
  return allocations.count();
}

// The runs recorded from: the paper's two scenarios, `seeds` draws of paper_arrow's
// --random-init, and a generated V of `generated_uavs` (0: none) with `generated_seed`.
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
    std::ifstream f(arrow_path);
    std::stringstream text;
    text << f.rdbuf();
    GeneratorOptions opt;
    opt.uavs = generated_uavs;
    opt.seed = generated_seed;
    out.push_back({"v" + std::to_string(generated_uavs) + "_s" + std::to_string(generated_seed),
                   generateScenario(text.str(), arrow_path, opt).scenario, false});
  }
  if (tiny)
    for (Source& s : out) s.scenario.duration_s = s.sharp ? 120 : 60;
  return out;
}

// One table row of solve figures.
void printRow(const char* name, const nlohmann::json& s, const std::string& extra) {
  std::printf("%-18s %8.1f %8.1f %8.1f %8.1f %8.1f %9.0f %9d%s\n", name, s["p50_us"].get<double>(),
              s["p99_us"].get<double>(), s["max_us"].get<double>(), s["cpu_p50_us"].get<double>(),
              s["cpu_p99_us"].get<double>(), s["iterations_p50"].get<double>(),
              s["instances"].get<int>(), extra.c_str());
}

std::string machineName() {
  utsname u{};
  uname(&u);
  std::string cpu = "unknown cpu";
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return std::string(u.sysname) + " " + u.release + ", " + cpu + ", " +
         std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " cores";
}

struct ChildRun {
  int exit_code = -1;
  double wall_s = 0;
  double max_rss_mb = 0;   // of the largest descendant reaped (ru_maxrss of children)
  double cpu_s = 0;        // user + system of all reaped descendants
};

// Runs a command (no shell) and waits for it; resource use of the whole reaped subtree.
ChildRun runChild(const std::vector<std::string>& argv, const fs::path& log) {
  ChildRun r;
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* out = std::fopen(log.c_str(), "w");
    if (out) {
      dup2(fileno(out), 1);
      dup2(fileno(out), 2);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  rusage rc{};
  getrusage(RUSAGE_CHILDREN, &rc);
  r.max_rss_mb = static_cast<double>(rc.ru_maxrss) / 1024.0;
  r.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skein-bench: solver comparison, allocation count and end-to-end timings"};
  std::string scenarios_dir = "deploy/scenarios", out = "bench.json", work = "results/bench";
  int per_kind = 100, repeats = 5, alloc_solves = 1000;
  bool tiny = false, e2e = false;
  std::vector<int> scale_n{5, 10, 20, 50};
  std::vector<std::string> plan_exchange{"relayed", "direct"};
  // The seeds with the most steps with binding separation rows of seeds 1..24 in safe mode.
  std::vector<std::uint64_t> random_init{4, 14, 7};
  int generated_uavs = 20;
  std::uint64_t generated_seed = 1;
  std::string only_solver, only_mode, only_kind;
  app.add_option("--scenarios", scenarios_dir, "Folder with paper_arrow.yaml and paper_sharp_turn.yaml")
      ->capture_default_str();
  app.add_option("--out", out, "Where to write bench.json")->capture_default_str();
  app.add_option("--work", work, "Folder for the runs' outputs")->capture_default_str();
  app.add_option("--per-kind", per_kind, "Recorded instances per kind (a uniform sample of all runs)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--repeats", repeats, "Solves per instance (the fastest counts)")->capture_default_str();
  app.add_option("--random-init", random_init,
                 "Also record from paper_arrow with these --random-init seeds")
      ->capture_default_str();
  app.add_option("--generated-uavs", generated_uavs,
                 "Also record from a generated V of this many UAVs (skein-scenario; 0: none)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  app.add_option("--generated-seed", generated_seed, "Seed of the generated scenario")->capture_default_str();
  app.add_flag("--tiny", tiny, "A tiny size, to check that the benchmark runs (ctest)");
  app.add_flag("--e2e", e2e, "Also time skein-sim and the DDS runs (needs the executables beside this one)");
  app.add_option("--scale", scale_n, "Agent counts of the DDS scale runs")->capture_default_str();
  int scale_safety_seeds = 5;
  app.add_option("--scale-safety-seeds", scale_safety_seeds,
                 "Seeds 1..S of each scale scenario flown in process for its collision count (0: none)")
      ->capture_default_str();
  app.add_option("--plan-exchange", plan_exchange,
                 "skein-ground --plan-exchange of the DDS runs (the first is bench.json's \"dds\")")
      ->check(CLI::IsMember({"relayed", "direct"}))
      ->capture_default_str();
  app.add_option("--only-solver", only_solver,
                 "Solve the recorded instances with this one variant only, print its figures and stop "
                 "(for a profiler: callgrind --toggle-collect='*solveAll*')")
      ->check(CLI::IsMember({"default", "finite_difference", "cold_start", "ipopt"}));
  app.add_option("--mode", only_mode,
                 "With --only-solver: the instances' avoidance mode (default: safe for the default "
                 "solver, paper for the others; IPOPT has paper mode only)")
      ->check(CLI::IsMember({"safe", "paper"}));
  std::vector<std::string> all_kinds = kSafeKinds;
  all_kinds.insert(all_kinds.end(), kPaperKinds.begin(), kPaperKinds.end());
  app.add_option("--kind", only_kind, "With --only-solver: the instances of this kind only")
      ->check(CLI::IsMember(all_kinds));
  CLI11_PARSE(app, argc, argv);
  if (tiny) {
    per_kind = 5;
    repeats = 1;
    alloc_solves = 50;
    random_init.resize(std::min<std::size_t>(random_init.size(), 1));
  }
  if (only_mode.empty()) only_mode = only_solver == "default" ? "safe" : "paper";
  if (only_solver == "ipopt" && only_mode == "safe") {
    spdlog::error("--only-solver ipopt: IPOPT has no safety rows (--mode paper)");
    return skein::kExitBadInput;
  }
  if (only_solver == "ipopt" && !ipoptAvailable()) {
    spdlog::error("--only-solver ipopt: this build has no IPOPT backend");
    return skein::kExitBadInput;
  }

  nlohmann::json bench;
  bench["machine"] = machineName();
  // Paper-mode instances: bench.json's "solve", "solve_by_kind", "instances_by_kind" (the
  // variants compared, as before safe mode existed); safe-mode ones: bench.json's "safe".
  Recording paper_run, safe_run;
  try {
    const std::vector<Source> sources =
        loadSources(scenarios_dir, random_init, generated_uavs, generated_seed, tiny);
    for (const Source& s : sources)
      bench["sources"].push_back({{"name", s.name},
                                  {"uavs", static_cast<int>(s.scenario.uavs.size())},
                                  {"steps", s.scenario.steps()}});
    if (only_solver.empty() || only_mode == "safe")
      safe_run = recordAll(sources, AvoidanceMode::kSafe, per_kind);
    if (only_solver.empty() || only_mode == "paper")
      paper_run = recordAll(sources, AvoidanceMode::kPaper, per_kind);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return skein::kExitBadInput;
  }
  const std::vector<Instance>& safe = safe_run.instances;
  const std::vector<Instance>& paper = paper_run.instances;
  bench["candidates_by_source"] = paper_run.seen;
  bench["safe"]["candidates_by_source"] = safe_run.seen;
  for (const auto* set : {&safe, &paper}) {
    if (set->empty()) continue;
    std::map<std::string, int> counts;
    for (const Instance& in : *set) ++counts[in.kind];
    std::string list;
    for (const auto& [kind, n] : counts) list += (list.empty() ? "" : ", ") + kind + " " + std::to_string(n);
    spdlog::info("recorded {} {}-mode instances: {}", set->size(), set == &safe ? "safe" : "paper", list);
  }

  if (!only_solver.empty()) {
    const Variant& v = variant(only_solver);
    std::vector<Instance> set;
    for (const Instance& in : only_mode == "safe" ? safe : paper)
      if (only_kind.empty() || in.kind == only_kind) set.push_back(in);
    if (set.empty()) {
      spdlog::error("--kind {}: no {}-mode instance of that kind", only_kind, only_mode);
      return skein::kExitBadInput;
    }
    const bool ipopt = v.backend == SolverBackend::kIpopt;
    const nlohmann::json r = summarise(set, solveAll(set, {v}, ipopt ? 1 : repeats)[0], nullptr);
    std::printf("%s (%s mode): p50 %.1f us, p99 %.1f us, max %.1f us, evaluations p50 %.0f, mean %.1f, "
                "max %.0f over %d instances\n",
                only_solver.c_str(), only_mode.c_str(), r["p50_us"].get<double>(), r["p99_us"].get<double>(),
                r["max_us"].get<double>(), r["iterations_p50"].get<double>(),
                r["iterations_mean"].get<double>(), r["iterations_max"].get<double>(),
                r["instances"].get<int>());
    return skein::kExitOk;
  }

  // Paper mode: the default, finite differences and cold start interleaved; IPOPT (~500x
  // slower) apart. Costs against the default's.
  const Variant& def = variant("default");
  const auto slsqp = solveAll(paper, {def, variant("finite_difference"), variant("cold_start")}, repeats);
  const std::vector<double> ref_costs = costsOf(slsqp[0]);
  bench["solve"]["default"] = summarise(paper, slsqp[0], &ref_costs);
  bench["solve"]["finite_difference"] = summarise(paper, slsqp[1], &ref_costs);
  bench["solve"]["cold_start"] = summarise(paper, slsqp[2], &ref_costs);
  if (ipoptAvailable())
    bench["solve"]["ipopt"] = summarise(paper, solveAll(paper, {variant("ipopt")}, 1)[0], &ref_costs);
  else
    bench["solve"]["ipopt"] = nullptr;
  describeKinds(paper, slsqp[0], AvoidanceMode::kPaper, bench);  // per kind: the default
  describeEveryStep(paper_run, repeats, bench);

  // Safe mode (the default controller): the default solver, overall and per kind.
  const auto safe_results = solveAll(safe, {def}, repeats)[0];
  nlohmann::json& sb = bench["safe"];
  sb["solve"] = summarise(safe, safe_results, nullptr);
  describeKinds(safe, safe_results, AvoidanceMode::kSafe, sb);
  describeEveryStep(safe_run, repeats, sb);
  sb["active_row_m"] = kActiveRow_m;
  // Safe mode's solve-time figures, on the kinds as recorded ("solve") and on every step.
  auto met = [](const nlohmann::json& s) {
    return s["p50_us"].get<double>() <= 200.0 && s["p99_us"].get<double>() <= 2000.0;
  };
  sb["targets"] = {{"p50_us", 200.0},
                   {"p99_us", 2000.0},
                   {"met", met(sb["solve"])},
                   {"met_every_step", met(sb["solve_every_step"])}};

  bench["allocations_per_solve"] = static_cast<double>(countAllocations(paper, alloc_solves)) / alloc_solves;
  sb["allocations_per_solve"] = static_cast<double>(countAllocations(safe, alloc_solves)) / alloc_solves;
  bench["allocation_solves"] = alloc_solves;
  bench["allocations_per_step"] = {{"safe", allocationFigures(safe_run.allocations)},
                                   {"paper", allocationFigures(paper_run.allocations)}};


  if (e2e) {
    const fs::path bin = fs::canonical("/proc/self/exe").parent_path();
    fs::create_directories(work);
    const std::string arrow_yaml = scenarios_dir + "/paper_arrow.yaml";
    const ChildRun sim = runChild({(bin / "skein-sim").string(), "--scenario", arrow_yaml, "--out",
                                   work + "/sim", "--quiet", "--no-plots"},
                                  fs::path(work) / "sim.log");
    bench["sim"] = {{"scenario", "paper_arrow"}, {"wall_s", sim.wall_s}, {"exit_code", sim.exit_code}};
    const nlohmann::json sim_summary = readJsonFile(fs::path(work) / "sim" / "summary.json");
    if (!sim_summary.is_null()) bench["sim"]["steps_wall_s"] = sim_summary["wall_s"];
    // The distributed runs (bench_e2e.cpp): 5 agents, then the scale runs.
    skein::bench::E2eOptions dds_opt;
    dds_opt.bin_dir = bin.string();
    dds_opt.scenarios_dir = scenarios_dir;
    dds_opt.deploy_dir = fs::absolute(scenarios_dir).parent_path().string();
    dds_opt.work_dir = fs::absolute(work).string();
    dds_opt.scale_n = scale_n;
    dds_opt.safety_seeds = scale_safety_seeds;
    dds_opt.plan_exchange = plan_exchange;
    skein::bench::runE2e(dds_opt, bench);
  } else {
    bench["sim"] = nullptr;
  }

  // The tables.
  std::printf("\nskein-bench on %s\n", bench["machine"].get<std::string>().c_str());
  auto kindHeader = [](const char* first) {
    std::printf("%-18s %8s %8s %8s %8s %8s %9s %9s\n", first, "p50_us", "p99_us", "max_us",
                "cpu_p50", "cpu_p99", "evals_p50", "instances");
  };
  std::printf("\nsafe mode (controller.avoidance: safe, the default), default solver, by kind:\n");
  kindHeader("kind");
  for (const std::string& kind : kSafeKinds) {
    if (!sb["solve_by_kind"].contains(kind)) continue;
    const auto& rows = sb["rows_by_kind"][kind];
    char extra[128];
    std::snprintf(extra, sizeof extra, "  rows p50: %.0f plane (%.0f binding), %.0f circle (%.0f binding)",
                  rows["plane"]["p50"].get<double>(), rows["active_plane"]["p50"].get<double>(),
                  rows["circle"]["p50"].get<double>(), rows["active_circle"]["p50"].get<double>());
    printRow(kind.c_str(), sb["solve_by_kind"][kind], extra);
  }
  auto verdict = [](bool met) {
    return std::string("  (target p50 <= 200, p99 <= 2000: ") + (met ? "met)" : "NOT met)");
  };
  printRow("all kinds", sb["solve"], verdict(sb["targets"]["met"].get<bool>()));
  printRow("every step", sb["solve_every_step"], verdict(sb["targets"]["met_every_step"].get<bool>()));
  std::printf("(every step: a uniform sample of every UAV step of the runs, kinds %s)\n",
              sb["every_step_kinds"].dump().c_str());

  std::printf("\npaper mode (controller.avoidance: paper), solver variants:\n");
  std::printf("%-18s %10s %10s %10s %14s %10s\n", "solver", "p50_us", "p99_us", "evals_p50",
              "cost_rel_diff", "instances");
  for (const char* v : {"default", "finite_difference", "cold_start", "ipopt"}) {
    const auto& s = bench["solve"][v];
    if (s.is_null()) {
      std::printf("%-18s (not built)\n", v);
      continue;
    }
    std::printf("%-18s %10.1f %10.1f %10.0f %14.2e %10d%s\n", v, s["p50_us"].get<double>(),
                s["p99_us"].get<double>(), s["iterations_p50"].get<double>(),
                s["cost_rel_diff"].get<double>(), s["instances"].get<int>(),
                s["same_optimum"].get<bool>() ? "" : "  NOT the same optimum");
  }
  const double d50 = bench["solve"]["default"]["p50_us"].get<double>();
  std::printf("speed-up (p50): finite differences %.1fx, cold start %.1fx%s\n",
              bench["solve"]["finite_difference"]["p50_us"].get<double>() / d50,
              bench["solve"]["cold_start"]["p50_us"].get<double>() / d50,
              bench["solve"]["ipopt"].is_null()
                  ? ""
                  : (", IPOPT " + std::to_string(bench["solve"]["ipopt"]["p50_us"].get<double>() / d50) + "x").c_str());
  std::printf("paper mode, default solver, by kind:\n");
  kindHeader("kind");
  for (const std::string& kind : kPaperKinds)
    if (bench["solve_by_kind"].contains(kind)) printRow(kind.c_str(), bench["solve_by_kind"][kind], "");
  printRow("every step", bench["solve_every_step"], "");

  std::printf("\nheap allocations per steady-state solve: safe %.3f, paper %.3f (over %d solves each)\n",
              sb["allocations_per_solve"].get<double>(), bench["allocations_per_solve"].get<double>(),
              alloc_solves);
  for (const char* m : {"safe", "paper"}) {
    const auto& a = bench["allocations_per_step"][m];
    std::printf("heap allocations per control step, %s mode: %.3f over %ld steps (UavAgentCore::step "
                "after %d warm-up steps); per plan received %.3f over %ld\n",
                m, a["per_step"].get<double>(), a["steps"].get<long>(), kWarmupSteps,
                a["per_plan_received"].get<double>(), a["plans_received"].get<long>());
  }
  if (!bench["sim"].is_null())
    std::printf("skein-sim paper_arrow: %.3f s wall (process), %.3f s of steps\n",
                bench["sim"]["wall_s"].get<double>(),
                bench["sim"].value("steps_wall_s", 0.0));
  std::printf("%s", skein::bench::formatE2e(bench).c_str());

  std::ofstream f(out);
  if (!f) {
    spdlog::error("cannot write {}", out);
    return skein::kExitRunFailed;
  }
  f << bench.dump(2) << "\n";
  spdlog::info("wrote {}", out);
  // The scale curve as a gnuplot table (deploy/bench.sh draws it): n, then steps/s and CPU
  // seconds per step of every (plan exchange, discovery) pair ("nan" where a run did not complete
  // or was not made).
  if (bench.contains("scale") && bench["scale"].is_array() && !bench["scale"].empty()) {
    const std::string dat = fs::path(out).replace_extension("").string() + "_scale.dat";
    std::map<int, std::map<std::string, std::pair<double, double>>> rows;
    for (const auto& r : bench["scale"]) {
      const bool ok = r.value("completed", false);
      const double nan = std::nan("");
      const std::string key = r.value("plan_exchange", std::string("direct")) + "_" +
                              r.value("discovery", std::string("simple"));
      rows[r.value("n", 0)][key] = {ok ? r.value("steps_per_s", nan) : nan,
                                    ok ? r.value("cpu_s_per_step", nan) : nan};
    }
    const char* keys[] = {"relayed_simple", "relayed_server", "direct_simple", "direct_server"};
    std::ofstream d(dat);
    d << "# n";
    for (const char* k : keys) d << " steps_per_s_" << k;
    for (const char* k : keys) d << " cpu_s_per_step_" << k;
    d << "\n";
    for (const auto& [n, by] : rows) {
      auto get = [&](const char* k, bool cpu) {
        const auto it = by.find(k);
        return it == by.end() ? std::nan("") : (cpu ? it->second.second : it->second.first);
      };
      d << n;
      for (const bool cpu : {false, true})
        for (const char* k : keys) d << " " << get(k, cpu);
      d << "\n";
    }
    spdlog::info("wrote {}", dat);
  }
  return skein::kExitOk;
}
