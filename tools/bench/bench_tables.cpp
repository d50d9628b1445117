// The tables skein-bench prints, and the scale curve's data file.
#include <spdlog/spdlog.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "bench.hpp"
#include "bench_e2e.hpp"
#include "bench_fleet.hpp"

namespace fs = std::filesystem;

namespace skein::bench {

namespace {

void kindHeader(const char* first) {
  std::printf("%-18s %8s %8s %8s %8s %8s %9s %9s\n", first, "p50_us", "p99_us", "max_us",
              "cpu_p50", "cpu_p99", "evals_p50", "instances");
}

// Safe mode: the default solver by kind, over all kinds and over every step.
void printSafe(const nlohmann::json& sb) {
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
}

// Paper mode: the solver variants, then the default solver by kind.
void printPaper(const nlohmann::json& bench) {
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
}

}  // namespace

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

void printTables(const nlohmann::json& bench, int alloc_solves) {
  std::printf("\nskein-bench on %s\n", bench["machine"].get<std::string>().c_str());
  const nlohmann::json& sb = bench["safe"];
  printSafe(sb);
  printPaper(bench);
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
  std::printf("%s", formatE2e(bench).c_str());
  std::printf("%s", formatFleet(bench).c_str());
}

void writeScaleTable(const nlohmann::json& bench, const std::string& out) {
  if (!bench.contains("scale") || !bench["scale"].is_array() || bench["scale"].empty()) return;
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
  for (const auto& row : rows) {
    const auto& by = row.second;  // not a structured binding: C++17 lambdas cannot capture one
    auto get = [&](const char* k, bool cpu) {
      const auto it = by.find(k);
      return it == by.end() ? std::nan("") : (cpu ? it->second.second : it->second.first);
    };
    d << row.first;
    for (const bool cpu : {false, true})
      for (const char* k : keys) d << " " << get(k, cpu);
    d << "\n";
  }
  spdlog::info("wrote {}", dat);
}

}  // namespace skein::bench
