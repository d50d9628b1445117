// skein-bench: the performance figures of the project, measured in one run.
//  1. Records real NMPC instances, in both avoidance modes, from paper_arrow, paper_sharp_turn,
//     a few --random-init draws of paper_arrow and a generated V of N = 20 (Source): in safe
//     mode (the default) instances with separating-plane rows that bind at the solution, with
//     only inactive plane rows, with obstacle-clearance rows, and without rows; in paper mode
//     straight flight, obstacle mode, inter-UAV penalty and the sharp turn's saturated steps.
//     A uniform sample of each kind over all runs (Reservoir) is kept.
//     In safe mode also from the sweep families' worlds (--family-seeds), each family apart.
//  2. Solves each: safe mode with the default solver (SLSQP, analytic gradients, warm start);
//     paper mode with the default, SLSQP with finite differences, SLSQP without warm start and
//     IPOPT (which has no safety rows): solve time p50/p99, evaluations, cost against the default.
//  3. Counts heap allocations across 1000 steady-state solves (skein_allocation_counter) and
//     across every control step of the recorded runs after a warm-up (UavAgentCore::step; the
//     plans received between steps, receivePlan, apart).
//  4. End to end (--e2e): wall time of skein-sim, of the lockstep DDS run with 5 agents, and
//     DDS runs with N agents from a generated scenario; the fleet rows (--fleet: N agents with
//     the discovery server on loopback and over namespace hosts, beside the plain-UDP floor).
// Timings are noisy: this is a benchmark, never a test. Writes bench.json (--out).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench.hpp"
#include "bench_children.hpp"
#include "bench_dds_floor.hpp"
#include "bench_e2e.hpp"
#include "bench_fleet.hpp"
#include "bench_udp_floor.hpp"
#include "skein/process/cli.hpp"
#include "skein/protocol/exit_codes.hpp"
#include "skein/results/run_output.hpp"

namespace fs = std::filesystem;
using namespace skein;
using namespace skein::bench;

namespace {

// The command line.
struct Options {
  std::string scenarios_dir = "deploy/scenarios", out = "bench.json", work = "results/bench";
  int per_kind = 100, repeats = 5, alloc_solves = 1000;
  bool tiny = false, e2e = false;
  std::vector<int> scale_n{5, 10, 20, 50};
  int scale_safety_seeds = 5;
  std::vector<std::string> plan_exchange{"relayed", "direct"};
  std::vector<std::string> security{"plain", "secure"};
  // The seeds with the most steps with binding separation rows of seeds 1..24 in safe mode.
  std::vector<std::uint64_t> random_init{4, 14, 7};
  int generated_uavs = 20;
  std::uint64_t generated_seed = 1;
  std::vector<std::uint64_t> family_seeds{1, 2};
  std::string only_solver, only_mode, only_kind;
  std::vector<int> fleet_n{50, 100};
  int fleet_hosts = 3;
  bool only_fleet = false;
  int udp_echo_port = 0;  // > 0: one process of the UDP floor (bench_udp_floor.hpp), nothing else
  double udp_spin_us = 0;
  int dds_echo_id = 0;  // > 0: one process of the Fast DDS floor (bench_dds_floor.hpp), nothing else
  skein::bench::DdsFloorSetup dds_echo;
};

// The solver part: the recorded instances, where they come from, how often each is solved.
void addRecordOptions(CLI::App& app, Options& o) {
  app.add_option("--scenarios", o.scenarios_dir, "Folder with paper_arrow.yaml and paper_sharp_turn.yaml")
      ->capture_default_str();
  app.add_option("--out", o.out, "Where to write bench.json")->capture_default_str();
  app.add_option("--work", o.work, "Folder for the runs' outputs")->capture_default_str();
  app.add_option("--per-kind", o.per_kind, "Recorded instances per kind (a uniform sample of all runs)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--repeats", o.repeats, "Solves per instance (the fastest counts)")->capture_default_str();
  app.add_option("--random-init", o.random_init,
                 "Also record from paper_arrow with these --random-init seeds")
      ->capture_default_str();
  app.add_option("--generated-uavs", o.generated_uavs,
                 "Also record from a generated V of this many UAVs (skein-scenario; 0: none)")
      ->check(CLI::Range(0, 128))
      ->capture_default_str();
  app.add_option("--generated-seed", o.generated_seed, "Seed of the generated scenario")->capture_default_str();
  app.add_option("--family-seeds", o.family_seeds,
                 "Seeds of each sweep family's worlds recorded in safe mode (bench.json safe.families; "
                 "none: no family)")
      ->capture_default_str();
  app.add_flag("--tiny", o.tiny, "A tiny size, to check that the benchmark runs (ctest)");
}

// The end-to-end part: which DDS runs of how many agents.
void addE2eOptions(CLI::App& app, Options& o) {
  app.add_flag("--e2e", o.e2e, "Also time skein-sim and the DDS runs (needs the executables beside this one)");
  app.add_option("--scale", o.scale_n, "Agent counts of the DDS scale runs")->capture_default_str();
  app.add_option("--fleet", o.fleet_n,
                 "Agent counts of the fleet rows (discovery server, relayed plans; with the UDP floor)")
      ->capture_default_str();
  app.add_option("--fleet-hosts", o.fleet_hosts,
                 "Namespace hosts the fleet rows are also spread over (deploy/hosts.sh, root; 0: none)")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  app.add_flag("--only-fleet", o.only_fleet, "Run the fleet rows only (no solver part, no other DDS run)");
}

// One process of the UDP or Fast DDS floor (bench_udp_floor.hpp, bench_dds_floor.hpp), as the
// bench itself starts it.
void addFloorProcessOptions(CLI::App& app, Options& o) {
  app.add_option("--udp-echo", o.udp_echo_port, "(internal) one process of the UDP floor");
  app.add_option("--udp-spin-us", o.udp_spin_us, "(internal) its spin per tick");
  app.add_option("--dds-echo", o.dds_echo_id, "(internal) one process of the Fast DDS floor, as UAV ID");
  app.add_option("--dds-echo-of", o.dds_echo.n, "(internal) its fan-out");
  app.add_option("--dds-echo-plan-length", o.dds_echo.plan_length, "(internal) its plans' points - 1");
  app.add_option("--dds", o.dds_echo.dds_file, "(internal) its participant profile");
  app.add_option("--qos", o.dds_echo.qos_file, "(internal) its QoS file");
  app.add_option("--domain", o.dds_echo.domain, "(internal) its DDS domain");
}

// How the DDS runs fly, and the scale rows' safety seeds.
void addE2eRunOptions(CLI::App& app, Options& o) {
  app.add_option("--scale-safety-seeds", o.scale_safety_seeds,
                 "Seeds 1..S of each scale scenario flown in process for its collision count (0: none)")
      ->capture_default_str();
  app.add_option("--plan-exchange", o.plan_exchange,
                 "skein-ground --plan-exchange of the DDS runs (the first is bench.json's \"dds\")")
      ->check(CLI::IsMember({"relayed", "direct"}))
      ->capture_default_str();
  app.add_option("--security", o.security,
                 "DDS runs without and/or with DDS Security (skein-ground --security; keys made by "
                 "deploy/security/make_keys.sh; secure scale rows with simple discovery only)")
      ->check(CLI::IsMember({"plain", "secure"}))
      ->capture_default_str();
}

// --only-solver: one solver variant on the recorded instances, for a profiler.
void addOnlySolverOptions(CLI::App& app, Options& o) {
  app.add_option("--only-solver", o.only_solver,
                 "Solve the recorded instances with this one variant only, print its figures and stop "
                 "(for a profiler: callgrind --toggle-collect='*solveAll*')")
      ->check(CLI::IsMember({"default", "finite_difference", "cold_start", "ipopt"}));
  app.add_option("--mode", o.only_mode,
                 "With --only-solver: the instances' avoidance mode (default: safe for the default "
                 "solver, paper for the others; IPOPT has paper mode only)")
      ->check(CLI::IsMember({"safe", "paper"}));
  std::vector<std::string> all_kinds = kSafeKinds;
  all_kinds.insert(all_kinds.end(), kPaperKinds.begin(), kPaperKinds.end());
  app.add_option("--kind", o.only_kind, "With --only-solver: the instances of this kind only")
      ->check(CLI::IsMember(all_kinds));
}

// In the order --help lists them.
void addOptions(CLI::App& app, Options& o) {
  addRecordOptions(app, o);
  addE2eOptions(app, o);
  addFloorProcessOptions(app, o);
  addE2eRunOptions(app, o);
  addOnlySolverOptions(app, o);
}

// --tiny and --only-solver's defaults; false (logged) when the options do not go together.
bool settle(Options& o) {
  if (o.tiny) {
    o.per_kind = 5;
    o.repeats = 1;
    o.alloc_solves = 50;
    o.random_init.resize(std::min<std::size_t>(o.random_init.size(), 1));
    o.family_seeds.resize(std::min<std::size_t>(o.family_seeds.size(), 1));
  }
  if (o.only_mode.empty()) o.only_mode = o.only_solver == "default" ? "safe" : "paper";
  if (o.only_solver == "ipopt" && o.only_mode == "safe") {
    spdlog::error("--only-solver ipopt: IPOPT has no safety rows (--mode paper)");
    return false;
  }
  if (o.only_solver == "ipopt" && !ipoptAvailable()) {
    spdlog::error("--only-solver ipopt: this build has no IPOPT backend");
    return false;
  }
  return true;
}

// Paper-mode instances: bench.json's "solve", "solve_by_kind", "instances_by_kind" (the
// variants compared, as before safe mode existed); safe-mode ones: bench.json's "safe".
struct Recordings {
  Recording paper, safe;
};

// Records the instances of the modes asked for (both without --only-solver); throws on bad input.
Recordings recordInstances(const Options& o, nlohmann::json& bench) {
  Recordings r;
  const std::vector<Source> sources =
      loadSources(o.scenarios_dir, o.random_init, o.generated_uavs, o.generated_seed, o.tiny);
  for (const Source& s : sources)
    bench["sources"].push_back({{"name", s.name},
                                {"uavs", static_cast<int>(s.scenario.uavs.size())},
                                {"steps", s.scenario.steps()}});
  if (o.only_solver.empty() || o.only_mode == "safe") r.safe = recordAll(sources, AvoidanceMode::kSafe, o.per_kind);
  if (o.only_solver.empty() || o.only_mode == "paper")
    r.paper = recordAll(sources, AvoidanceMode::kPaper, o.per_kind);
  bench["candidates_by_source"] = r.paper.seen;
  bench["safe"]["candidates_by_source"] = r.safe.seen;
  for (const auto* set : {&r.safe.instances, &r.paper.instances}) {
    if (set->empty()) continue;
    std::map<std::string, int> counts;
    for (const Instance& in : *set) ++counts[in.kind];
    std::string list;
    for (const auto& [kind, n] : counts) list += (list.empty() ? "" : ", ") + kind + " " + std::to_string(n);
    spdlog::info("recorded {} {}-mode instances: {}", set->size(), set == &r.safe.instances ? "safe" : "paper",
                 list);
  }
  return r;
}

// --only-solver: that variant's figures on the instances of --mode (and --kind), printed.
int onlySolver(const Options& o, const Recordings& r) {
  const Variant& v = variant(o.only_solver);
  std::vector<Instance> set;
  for (const Instance& in : o.only_mode == "safe" ? r.safe.instances : r.paper.instances)
    if (o.only_kind.empty() || in.kind == o.only_kind) set.push_back(in);
  if (set.empty()) {
    spdlog::error("--kind {}: no {}-mode instance of that kind", o.only_kind, o.only_mode);
    return skein::kExitBadInput;
  }
  const bool ipopt = v.backend == SolverBackend::kIpopt;
  const nlohmann::json s = summarise(set, solveAll(set, {v}, ipopt ? 1 : o.repeats)[0], nullptr);
  std::printf("%s (%s mode): p50 %.1f us, p99 %.1f us, max %.1f us, evaluations p50 %.0f, mean %.1f, "
              "max %.0f over %d instances\n",
              o.only_solver.c_str(), o.only_mode.c_str(), s["p50_us"].get<double>(), s["p99_us"].get<double>(),
              s["max_us"].get<double>(), s["iterations_p50"].get<double>(),
              s["iterations_mean"].get<double>(), s["iterations_max"].get<double>(),
              s["instances"].get<int>());
  return skein::kExitOk;
}

void solvePaper(const Options& o, const Recording& paper_run, nlohmann::json& bench) {
  const std::vector<Instance>& paper = paper_run.instances;
  const int repeats = o.repeats;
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
}

void solveSafe(const Options& o, const Recording& safe_run, nlohmann::json& bench) {
  const std::vector<Instance>& safe = safe_run.instances;
  const int repeats = o.repeats;
  const Variant& def = variant("default");
  // Safe mode (the default controller): the default solver, overall and per kind.
  const auto safe_results = solveAll(safe, {def}, repeats)[0];
  nlohmann::json& sb = bench["safe"];
  sb["solve"] = summarise(safe, safe_results, nullptr);
  describeKinds(safe, safe_results, AvoidanceMode::kSafe, sb);
  describeEveryStep(safe_run, repeats, sb);
  if (!o.family_seeds.empty())
    describeFamilies(o.scenarios_dir, o.family_seeds, o.per_kind, repeats, o.tiny, sb["families"]);
  sb["active_row_m"] = kActiveRow_m;
  // Safe mode's solve-time figures, on the kinds as recorded ("solve") and on every step.
  auto met = [](const nlohmann::json& s) {
    return s["p50_us"].get<double>() <= 200.0 && s["p99_us"].get<double>() <= 2000.0;
  };
  sb["targets"] = {{"p50_us", 200.0},
                   {"p99_us", 2000.0},
                   {"met", met(sb["solve"])},
                   {"met_every_step", met(sb["solve_every_step"])}};
  if (sb.contains("families")) {
    bool all = true;
    for (const auto& [name, f] : sb["families"].items()) all = all && met(f["solve_every_step"]);
    sb["targets"]["met_families"] = all;
  }
}

void countAllAllocations(const Options& o, const Recordings& r, nlohmann::json& bench) {
  const int n = o.alloc_solves;
  bench["allocations_per_solve"] = static_cast<double>(countAllocations(r.paper.instances, n)) / n;
  bench["safe"]["allocations_per_solve"] = static_cast<double>(countAllocations(r.safe.instances, n)) / n;
  bench["allocation_solves"] = n;
  bench["allocations_per_step"] = {{"safe", allocationFigures(r.safe.allocations)},
                                   {"paper", allocationFigures(r.paper.allocations)}};
}

// --e2e: skein-sim's wall time, then the distributed runs (bench_e2e.cpp): 5 agents, then the
// scale runs.
void endToEnd(const Options& o, nlohmann::json& bench) {
  const std::string& scenarios_dir = o.scenarios_dir;
  const std::string& work = o.work;
  const fs::path bin = fs::canonical("/proc/self/exe").parent_path();
  fs::create_directories(work);
  const std::string arrow_yaml = scenarios_dir + "/paper_arrow.yaml";
  const ChildRun sim = runChild({(bin / "skein-sim").string(), "--scenario", arrow_yaml, "--out",
                                 work + "/sim", "--quiet", "--no-plots"},
                                fs::path(work) / "sim.log");
  bench["sim"] = {{"scenario", "paper_arrow"}, {"wall_s", sim.wall_s}, {"exit_code", sim.exit_code}};
  const nlohmann::json sim_summary = readJsonFile(fs::path(work) / "sim" / "summary.json");
  if (!sim_summary.is_null()) bench["sim"]["steps_wall_s"] = sim_summary["wall_s"];
  skein::bench::E2eOptions dds_opt;
  dds_opt.bin_dir = bin.string();
  dds_opt.scenarios_dir = scenarios_dir;
  dds_opt.deploy_dir = fs::absolute(scenarios_dir).parent_path().string();
  dds_opt.work_dir = fs::absolute(work).string();
  dds_opt.scale_n = o.scale_n;
  dds_opt.safety_seeds = o.scale_safety_seeds;
  dds_opt.plan_exchange = o.plan_exchange;
  dds_opt.security = o.security;
  dds_opt.fleet_n = o.fleet_n;
  dds_opt.fleet_hosts = o.fleet_hosts;
  if (o.only_fleet) {
    int domain = dds_opt.first_domain;
    skein::bench::runFleet(dds_opt, arrow_yaml, domain, bench);
    return;
  }
  skein::bench::runE2e(dds_opt, bench);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skein-bench: solver comparison, allocation count and end-to-end timings"};
  Options o;
  addOptions(app, o);
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;
  if (o.udp_echo_port > 0) return runUdpEcho(o.udp_echo_port, o.udp_spin_us);
#ifdef SKEIN_BENCH_DDS_FLOOR
  if (o.dds_echo_id > 0) return skein::bench::runDdsEcho(o.dds_echo, o.dds_echo_id, o.udp_spin_us);
#endif
  if (!settle(o)) return skein::kExitBadInput;

  nlohmann::json bench;
  bench["machine"] = machineName();
  if (o.only_fleet) {
    endToEnd(o, bench);
    std::printf("%s", formatFleet(bench).c_str());
    std::ofstream(o.out) << bench.dump(2) << "\n";
    spdlog::info("wrote {}", o.out);
    return skein::kExitOk;
  }
  Recordings r;
  try {
    r = recordInstances(o, bench);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return skein::kExitBadInput;
  }
  if (!o.only_solver.empty()) return onlySolver(o, r);

  solvePaper(o, r.paper, bench);
  solveSafe(o, r.safe, bench);
  countAllAllocations(o, r, bench);
  if (o.e2e) {
    endToEnd(o, bench);
  } else {
    bench["sim"] = nullptr;
  }

  printTables(bench, o.alloc_solves);
  std::ofstream f(o.out);
  if (!f) {
    spdlog::error("cannot write {}", o.out);
    return skein::kExitRunFailed;
  }
  f << bench.dump(2) << "\n";
  spdlog::info("wrote {}", o.out);
  writeScaleTable(bench, o.out);
  return skein::kExitOk;
}
