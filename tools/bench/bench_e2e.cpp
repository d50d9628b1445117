#include "bench_e2e.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include "bench_fleet.hpp"
#include "bench_runs.hpp"
#include "skein/process/process.hpp"
#include "skein/results/run_output.hpp"

namespace skein::bench {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// A fleet's DDS Security files for `scenario` (make_keys.sh), in the work folder; "" when
// they could not be made (logged: no secure runs then).
std::string makeKeys(const E2eOptions& o, const std::string& scenario, const std::string& name) {
  const fs::path dir = fs::path(o.work_dir) / ("keys_" + name);
  fs::remove_all(dir);
  const std::vector<std::string> cmd = {o.deploy_dir + "/security/make_keys.sh", scenario, dir.string()};
  if (runTool(cmd) == 0) return dir.string();
  spdlog::error("e2e: {} failed: no secure runs of {}", process::commandLine(cmd), name);
  return "";
}

bool wants(const std::vector<std::string>& list, const char* item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

// bench.json "dds_by_plan_exchange" of one exchange: the medians of its completed runs.
json medians(const std::string& ex, const std::vector<json>& runs) {
  auto med = [&](const std::function<double(const json&)>& get) {
    std::vector<double> v;
    for (const json& r : runs)
      if (r.value("completed", false)) v.push_back(get(r));
    return median(v);
  };
  auto num = [](const json& r, const char* a, const char* b = nullptr) {
    const json& x = b ? r.value(a, json::object()).value(b, json(0.0)) : r.value(a, json(0.0));
    return x.is_number() ? x.get<double>() : 0.0;
  };
  return {{"agents", 5},
          {"plan_exchange", ex},
          {"wall_s", med([&](const json& r) { return num(r, "wall_s"); })},
          {"startup_s", med([&](const json& r) { return num(r, "startup_s"); })},
          {"steps_wall_s", med([&](const json& r) { return num(r, "steps_wall_s"); })},
          {"step_latency_us",
           {{"p50", med([&](const json& r) { return num(r["step_latency_us"], "p50"); })},
            {"p99", med([&](const json& r) { return num(r["step_latency_us"], "p99"); })}}},
          {"delivery_latency_us",
           {{"p50", med([&](const json& r) { return num(r["delivery_latency_us"], "p50"); })},
            {"p99", med([&](const json& r) { return num(r["delivery_latency_us"], "p99"); })}}},
          {"cpu_s_per_step", med([&](const json& r) { return num(r, "cpu_s_per_step"); })},
          {"rss_mb_per_agent", med([&](const json& r) { return num(r, "rss_mb_per_agent"); })},
          {"completed_runs", static_cast<int>(std::count_if(runs.begin(), runs.end(), [](const json& r) {
             return r.value("completed", false);
           }))},
          {"runs", runs}};
}

// 5 agents, paper_arrow, simple discovery: per plan exchange, the median of the repeats, each
// one listed. The runs of the exchanges alternate (the VM's speed drifts).
void runFiveAgents(const E2eOptions& o, const std::string& arrow, int& domain, json& bench) {
  std::map<std::string, std::vector<json>> runs_by, secure_by;
  const std::string keys = wants(o.security, "secure") ? makeKeys(o, arrow, "paper_arrow") : "";
  for (int i = 0; i < o.repeats; ++i)
    for (const std::string& ex : o.plan_exchange) {
      const std::string run = ex + "_" + std::to_string(i + 1);
      if (wants(o.security, "plain")) {
        spdlog::info("e2e: paper_arrow, 5 agents, plans {}, run {} of {} (domain {})", ex, i + 1, o.repeats, domain);
        runs_by[ex].push_back(runOne(o, arrow, 5, "simple", ex, domain++, "dds5_" + run).row);
      }
      if (!keys.empty()) {
        spdlog::info("e2e: paper_arrow, 5 agents, plans {}, secure, run {} of {} (domain {})", ex, i + 1,
                     o.repeats, domain);
        secure_by[ex].push_back(runOne(o, arrow, 5, "simple", ex, domain++, "dds5_secure_" + run, keys).row);
      }
    }
  bench["dds_by_plan_exchange"] = json::object();
  bench["dds_secure_by_plan_exchange"] = json::object();
  for (const std::string& ex : o.plan_exchange) {
    if (wants(o.security, "plain")) bench["dds_by_plan_exchange"][ex] = medians(ex, runs_by[ex]);
    if (!keys.empty()) bench["dds_secure_by_plan_exchange"][ex] = medians(ex, secure_by[ex]);
  }
  if (!o.plan_exchange.empty() && bench["dds_by_plan_exchange"].contains(o.plan_exchange.front()))
    bench["dds"] = bench["dds_by_plan_exchange"][o.plan_exchange.front()];
}

// Scale: N agents from skein-scenario (a V of N slots from paper_arrow), each discovery.
void runScale(const E2eOptions& o, const std::string& arrow, int& domain, json& bench) {
  json scale = json::array();
  for (int n : o.scale_n) {
    const std::string yaml = generateV(o, arrow, n);
    if (yaml.empty()) continue;
    const std::string keys =
        wants(o.security, "secure") ? makeKeys(o, yaml, "scale_n" + std::to_string(n)) : "";
    for (const std::string& ex : o.plan_exchange)
      for (const std::string& disc : o.discovery) {
        if (disc == "server" && !fs::exists("/usr/bin/fast-discovery-server")) {
          spdlog::warn("e2e: /usr/bin/fast-discovery-server not installed (fastdds-tools): no server runs");
          continue;
        }
        const std::string name = "scale_n" + std::to_string(n) + "_" + ex + "_" + disc;
        if (wants(o.security, "plain")) {
          spdlog::info("e2e: scale N = {}, plans {}, {} discovery (domain {})", n, ex, disc, domain);
          scale.push_back(runOne(o, yaml, n, disc, ex, domain++, name).row);
        }
        if (!keys.empty() && disc == "simple") {
          spdlog::info("e2e: scale N = {}, plans {}, {} discovery, secure (domain {})", n, ex, disc, domain);
          scale.push_back(runOne(o, yaml, n, disc, ex, domain++, name + "_secure", keys).row);
        }
      }
  }
  bench["scale"] = scale;
}

// Safety of the scale scenarios over several seeds (a DDS row flies one seed's start; its
// collisions say little about the next one): skein-sweep of the same generated V, seeds
// 1..safety_seeds, in process.
void runScaleSafety(const E2eOptions& o, const std::string& arrow, json& bench) {
  json safety = json::array();
  for (int n : o.scale_n) {
    if (o.safety_seeds <= 0) break;
    const fs::path out = fs::path(o.work_dir) / ("scale_safety_n" + std::to_string(n));
    const std::vector<std::string> cmd = {o.bin_dir + "/skein-sweep", "--scenario", arrow, "--generate", "v",
                                          "--uavs", std::to_string(n), "--seeds",
                                          "1.." + std::to_string(o.safety_seeds), "--jobs", "2", "--no-plots",
                                          "--quiet", "--out", out.string()};
    spdlog::info("e2e: scale N = {}: safety over seeds 1..{}", n, o.safety_seeds);
    const int rc = runTool(cmd);
    const json t = readJsonFile(out / "sweep.json");
    if (rc != 0 || !t.is_object()) {
      spdlog::error("e2e: {} failed (exit {})", process::commandLine(cmd), rc);
      continue;
    }
    json row = {{"n", n},
                {"seeds", "1.." + std::to_string(o.safety_seeds)},
                {"runs", t["runs"]},
                {"runs_with_collisions", t["runs_with_collisions"]},
                {"runs_with_incursions", t["runs_with_incursions"]},
                {"runs_not_formed", t["runs_not_formed"]},
                {"worst_min_separation_m", nullptr}};
    if (!t["worst_by_min_separation"].empty())
      row["worst_min_separation_m"] = t["worst_by_min_separation"][0]["min_separation_m"];
    safety.push_back(row);
  }
  bench["scale_safety"] = safety;
}

}  // namespace

void runE2e(const E2eOptions& o, nlohmann::json& bench) {
  fs::create_directories(o.work_dir);
  int domain = o.first_domain;
  const std::string arrow = o.scenarios_dir + "/paper_arrow.yaml";
  runFiveAgents(o, arrow, domain, bench);
  runScale(o, arrow, domain, bench);
  runScaleSafety(o, arrow, bench);
  runFleet(o, arrow, domain, bench);
}

std::string formatE2e(const nlohmann::json& bench) {
  std::string out;
  char buf[512];
  auto num = [](const json& j, const char* k) {
    return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
  };
  for (const char* security : {"plain", "secure"}) {
    const bool secure = std::string(security) == "secure";
    const json by_exchange =  // items() needs an lvalue
        bench.value(secure ? "dds_secure_by_plan_exchange" : "dds_by_plan_exchange", json::object());
    for (const auto& [ex, d] : by_exchange.items()) {
      std::snprintf(buf, sizeof buf,
                    "DDS lockstep paper_arrow, 5 agents, plans %s%s%s (median of %d completed runs): %.2f s wall, "
                    "start-up %.2f s, 400 steps %.2f s\n  step latency p50 %.0f us p99 %.0f us; plan delivery "
                    "p50 %.0f us p99 %.0f us; %.2f ms CPU/step; %.1f MB RSS/agent\n",
                    ex.c_str(), secure ? ", DDS Security" : "",
                    !secure && bench.contains("dds") && bench["dds"].value("plan_exchange", "") == ex ? " (\"dds\")" : "",
                    d.value("completed_runs", 0), num(d, "wall_s"), num(d, "startup_s"), num(d, "steps_wall_s"),
                    num(d["step_latency_us"], "p50"), num(d["step_latency_us"], "p99"),
                    num(d["delivery_latency_us"], "p50"), num(d["delivery_latency_us"], "p99"),
                    1e3 * num(d, "cpu_s_per_step"), num(d, "rss_mb_per_agent"));
      out += buf;
    }
  }
  if (bench.contains("scale") && bench["scale"].is_array() && !bench["scale"].empty()) {
    std::snprintf(buf, sizeof buf, "%5s %-8s %-9s %-6s %8s %9s %9s %8s %10s %10s %10s %9s %5s\n", "n", "plans", "discovery", "dds",
                  "wall_s", "startup_s", "steps/s", "lat_p50", "cpu_ms/st", "rss_mb/ag", "rss_max", "collide", "ok");
    out += buf;
    for (const json& r : bench["scale"]) {
      std::snprintf(buf, sizeof buf, "%5d %-8s %-9s %-6s %8.2f %9.2f %9.1f %8.0f %10.2f %10.1f %10.1f %9d %5s\n",
                    r.value("n", 0), r.value("plan_exchange", std::string("?")).c_str(),
                    r.value("discovery", std::string("?")).c_str(),
                    r.value("security", std::string("plain")).c_str(), num(r, "wall_s"),
                    num(r, "startup_s"), num(r, "steps_per_s"), num(r.value("step_latency_us", json::object()), "p50"),
                    1e3 * num(r, "cpu_s_per_step"), num(r, "rss_mb_per_agent"), num(r, "rss_mb_max"),
                    r.value("collisions", -1), r.value("completed", false) ? "yes" : "NO");
      out += buf;
    }
  }
  if (bench.contains("scale_safety") && bench["scale_safety"].is_array() && !bench["scale_safety"].empty()) {
    out += "scale scenarios over seeds (skein-sweep, in process):\n";
    for (const json& r : bench["scale_safety"]) {
      std::snprintf(buf, sizeof buf, "  N = %d seeds %s: %d runs, %d with collisions, %d with incursions, %d not all formed, worst separation %.1f m (continuous time)\n",
                    r.value("n", 0), r.value("seeds", std::string("?")).c_str(), r.value("runs", 0),
                    r.value("runs_with_collisions", -1), r.value("runs_with_incursions", -1),
                    r.value("runs_not_formed", -1), num(r, "worst_min_separation_m"));
      out += buf;
    }
  }
  return out;
}

}  // namespace skein::bench
