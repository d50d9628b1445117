// skein-bench: the performance figures of the project, measured in one run.
//  1. Records real NMPC instances from paper_arrow / paper_sharp_turn runs (straight flight,
//     obstacle mode, inter-UAV penalty, the sharp turn's saturated steps) and solves each with
//     the default (SLSQP, analytic gradients, warm start), SLSQP with finite differences, SLSQP
//     without warm start and IPOPT: solve time p50/p99, evaluations p50, cost against the default.
//  2. Counts heap allocations across 1000 steady-state solves (skein_allocation_counter).
//  3. End to end (--e2e): wall time of skein-sim, of the lockstep DDS run with 5 agents, and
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
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/allocation_counter.hpp"
#include "skein/run_output.hpp"
#include "skein/scenario.hpp"
#include "skein/simulation.hpp"
#include "bench_e2e.hpp"

namespace fs = std::filesystem;
using namespace skein;

namespace {

struct Instance {
  std::string kind;  // straight | obstacle | inter_uav | saturated
  ControllerParams params;
  NmpcProblem problem;
  InputSequence warm{};
  InputSequence cold{};
};

// Runs a scenario in process and keeps up to `per_kind` instances of each kind.
void record(const Scenario& sc, bool sharp, int per_kind, std::vector<Instance>& out,
            std::map<std::string, int>& counts) {
  InProcessSimulation sim(sc, sc.delay);
  ReferenceTrajectory ref(sc.reference);
  while (!sim.done()) {
    const double t = static_cast<double>(sim.currentStep()) * sc.dt_s;
    sim.step();
    for (const auto& uav : sim.uavs()) {
      FormationController& c = uav->controller();
      const NmpcProblem& pb = c.lastProblem();
      std::string kind;
      if (sharp) {
        if (std::abs(c.lastCommand()[1]) >= sc.controller.bounds.roll_max_rad - degToRad(0.1) &&
            ref.turnRateAt(t) != 0)
          kind = "saturated";
      } else if (pb.num_obstacles > 0) {
        kind = "obstacle";
      } else if (pb.num_avoided > 0) {
        kind = "inter_uav";
      } else if (ref.turnRateAt(t) == 0 && t > 60) {
        kind = "straight";  // formed or forming, no turn, no penalty
      }
      if (kind.empty() || counts[kind] >= per_kind) continue;
      ++counts[kind];
      Instance in;
      in.kind = kind;
      in.params = sc.controller;
      in.problem = pb;
      in.warm = c.lastGuess();
      for (int s = 0; s < sc.controller.horizon; ++s) in.cold[s] = pb.last_command;
      out.push_back(in);
    }
  }
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t r = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(r, 1, v.size()) - 1];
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

// Solves every instance with every variant, interleaved (instance by instance, repeat by repeat,
// variant by variant), so that the ratios between variants do not depend on how fast this VM
// happens to be during one variant's pass. Per instance the fastest of `repeats` counts. Costs
// are compared with reference_costs (or, when null, returned in costs_out for the first variant).
std::vector<nlohmann::json> solveAll(const std::vector<Instance>& instances,
                                     const std::vector<Variant>& variants,
                                     const std::vector<double>* reference_costs,
                                     std::vector<double>* costs_out, int repeats) {
  const std::size_t nv = variants.size();
  std::vector<std::vector<double>> times(nv), evals(nv), rel(nv);
  std::vector<int> failures(nv, 0);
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
    std::vector<SolveResult> best(nv);
    std::vector<double> t_best(nv, 1e300);
    for (int r = 0; r < repeats; ++r)
      for (std::size_t k = 0; k < nv; ++k) {
        const SolveResult res = solvers[k]->solve(in.problem, variants[k].warm ? in.warm : in.cold);
        if (res.solve_us < t_best[k]) {
          t_best[k] = res.solve_us;
          best[k] = res;
        }
      }
    for (std::size_t k = 0; k < nv; ++k) {
      failures[k] += isFailure(best[k].status);
      times[k].push_back(best[k].solve_us);
      evals[k].push_back(best[k].evaluations);
      const double cost = isFailure(best[k].status) ? std::nan("") : best[k].cost;
      if (k == 0 && costs_out) costs_out->push_back(cost);
      const double* ref = reference_costs ? &(*reference_costs)[i] : (costs_out ? &costs_out->back() : nullptr);
      if (ref) rel[k].push_back(std::abs(cost - *ref) / std::max(1.0, std::abs(*ref)));
    }
  }
  std::vector<nlohmann::json> out;
  for (std::size_t k = 0; k < nv; ++k) {
    double worst_rel = 0;
    for (double r : rel[k]) worst_rel = std::isfinite(r) ? std::max(worst_rel, r) : 1e300;
    out.push_back({{"p50_us", percentile(times[k], 50)},
                   {"p99_us", percentile(times[k], 99)},
                   {"iterations_p50", percentile(evals[k], 50)},
                   {"iterations_mean", std::accumulate(evals[k].begin(), evals[k].end(), 0.0) /
                                           std::max<std::size_t>(1, evals[k].size())},
                   {"iterations_max", evals[k].empty() ? 0.0 : *std::max_element(evals[k].begin(), evals[k].end())},
                   {"cost_rel_diff", worst_rel},
                   {"same_optimum", worst_rel <= 1e-3},
                   {"failures", failures[k]},
                   {"instances", static_cast<int>(instances.size())}});
  }
  return out;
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

nlohmann::json readJson(const fs::path& p) {
  std::ifstream f(p);
  if (!f) return nullptr;
  try {
    return nlohmann::json::parse(f);
  } catch (const std::exception&) {
    return nullptr;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skein-bench: solver comparison, allocation count and end-to-end timings"};
  std::string scenarios_dir = "deploy/scenarios", out = "bench.json", work = "results/bench";
  int per_kind = 100, repeats = 5, alloc_solves = 1000;
  bool tiny = false, e2e = false;
  std::vector<int> scale_n{5, 10, 20, 50};
  std::vector<std::string> plan_exchange{"relayed", "direct"};
  std::string only_solver;
  app.add_option("--scenarios", scenarios_dir, "Folder with paper_arrow.yaml and paper_sharp_turn.yaml")
      ->capture_default_str();
  app.add_option("--out", out, "Where to write bench.json")->capture_default_str();
  app.add_option("--work", work, "Folder for the runs' outputs")->capture_default_str();
  app.add_option("--per-kind", per_kind, "Recorded instances per kind")->capture_default_str();
  app.add_option("--repeats", repeats, "Solves per instance (the fastest counts)")->capture_default_str();
  app.add_flag("--tiny", tiny, "A tiny size, to check that the benchmark runs (ctest)");
  app.add_flag("--e2e", e2e, "Also time skein-sim and the DDS runs (needs the executables beside this one)");
  app.add_option("--scale", scale_n, "Agent counts of the DDS scale runs")->capture_default_str();
  app.add_option("--plan-exchange", plan_exchange,
                 "skein-ground --plan-exchange of the DDS runs (the first is bench.json's \"dds\")")
      ->check(CLI::IsMember({"relayed", "direct"}))
      ->capture_default_str();
  app.add_option("--only-solver", only_solver,
                 "Solve the recorded instances with this one variant only, print its figures and stop "
                 "(for a profiler: callgrind --toggle-collect='*solveAll*')")
      ->check(CLI::IsMember({"default", "finite_difference", "cold_start", "ipopt"}));
  CLI11_PARSE(app, argc, argv);
  if (tiny) {
    per_kind = 5;
    repeats = 1;
    alloc_solves = 50;
  }

  nlohmann::json bench;
  bench["machine"] = machineName();
  std::vector<Instance> instances;
  std::map<std::string, int> counts;
  try {
    Scenario arrow = loadScenario(scenarios_dir + "/paper_arrow.yaml");
    Scenario sharp = loadScenario(scenarios_dir + "/paper_sharp_turn.yaml");
    if (tiny) {
      arrow.duration_s = 60;
      sharp.duration_s = 120;
    }
    record(arrow, false, per_kind, instances, counts);
    record(sharp, true, per_kind, instances, counts);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  spdlog::info("recorded {} instances: straight {}, obstacle {}, inter_uav {}, saturated {}",
               instances.size(), counts["straight"], counts["obstacle"], counts["inter_uav"],
               counts["saturated"]);
  bench["instances_by_kind"] = counts;

  if (!only_solver.empty()) {
    if (only_solver == "ipopt" && !ipoptAvailable()) {
      spdlog::error("--only-solver ipopt: this build has no IPOPT backend");
      return 2;
    }
    const Variant& v = variant(only_solver);
    const bool ipopt = v.backend == SolverBackend::kIpopt;
    const nlohmann::json r = solveAll(instances, {v}, nullptr, nullptr, ipopt ? 1 : repeats)[0];
    std::printf("%s: p50 %.1f us, p99 %.1f us, evaluations p50 %.0f, mean %.1f, max %.0f over %d instances\n",
                only_solver.c_str(), r["p50_us"].get<double>(), r["p99_us"].get<double>(),
                r["iterations_p50"].get<double>(), r["iterations_mean"].get<double>(),
                r["iterations_max"].get<double>(), r["instances"].get<int>());
    return 0;
  }

  // The default, finite differences and cold start interleaved; IPOPT (~500x slower) apart.
  std::vector<double> ref_costs;
  const Variant& def = variant("default");
  const std::vector<nlohmann::json> slsqp =
      solveAll(instances, {def, variant("finite_difference"), variant("cold_start")}, nullptr, &ref_costs, repeats);
  bench["solve"]["default"] = slsqp[0];
  bench["solve"]["finite_difference"] = slsqp[1];
  bench["solve"]["cold_start"] = slsqp[2];
  if (ipoptAvailable())
    bench["solve"]["ipopt"] =
        solveAll(instances, {variant("ipopt")}, &ref_costs, nullptr, 1)[0];
  else
    bench["solve"]["ipopt"] = nullptr;
  // Per kind, the default only (where the time goes).
  for (const char* kind : {"straight", "obstacle", "inter_uav", "saturated"}) {
    std::vector<Instance> sub;
    for (const auto& in : instances)
      if (in.kind == kind) sub.push_back(in);
    if (!sub.empty()) bench["solve_by_kind"][kind] = solveAll(sub, {def}, nullptr, nullptr, repeats)[0];
  }

  const long allocs = countAllocations(instances, alloc_solves);
  bench["allocations_per_solve"] = static_cast<double>(allocs) / alloc_solves;
  bench["allocation_solves"] = alloc_solves;

  if (e2e) {
    const fs::path bin = fs::canonical("/proc/self/exe").parent_path();
    fs::create_directories(work);
    const std::string arrow_yaml = scenarios_dir + "/paper_arrow.yaml";
    const ChildRun sim = runChild({(bin / "skein-sim").string(), "--scenario", arrow_yaml, "--out",
                                   work + "/sim", "--quiet", "--no-plots"},
                                  fs::path(work) / "sim.log");
    bench["sim"] = {{"scenario", "paper_arrow"}, {"wall_s", sim.wall_s}, {"exit_code", sim.exit_code}};
    const nlohmann::json sim_summary = readJson(fs::path(work) / "sim" / "summary.json");
    if (!sim_summary.is_null()) bench["sim"]["steps_wall_s"] = sim_summary["wall_s"];
    // The distributed runs (bench_e2e.cpp): 5 agents, then the scale runs.
    skein::bench::E2eOptions dds_opt;
    dds_opt.bin_dir = bin.string();
    dds_opt.scenarios_dir = scenarios_dir;
    dds_opt.deploy_dir = fs::absolute(scenarios_dir).parent_path().string();
    dds_opt.work_dir = fs::absolute(work).string();
    dds_opt.scale_n = scale_n;
    dds_opt.plan_exchange = plan_exchange;
    skein::bench::runE2e(dds_opt, bench);
  } else {
    bench["sim"] = nullptr;
  }

  // The table.
  std::printf("\nskein-bench on %s\n", bench["machine"].get<std::string>().c_str());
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
  std::printf("heap allocations per steady-state solve: %.3f (over %d solves)\n",
              bench["allocations_per_solve"].get<double>(), alloc_solves);
  if (!bench["sim"].is_null())
    std::printf("skein-sim paper_arrow: %.3f s wall (process), %.3f s of steps\n",
                bench["sim"]["wall_s"].get<double>(),
                bench["sim"].value("steps_wall_s", 0.0));
  std::printf("%s", skein::bench::formatE2e(bench).c_str());

  std::ofstream f(out);
  if (!f) {
    spdlog::error("cannot write {}", out);
    return 1;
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
  return 0;
}
