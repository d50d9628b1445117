#include "bench_e2e.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <thread>

#include "bench_children.hpp"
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

}  // namespace

process::Child startDiscoveryServer(const E2eOptions& o, int domain, const std::string& name, std::string& dds) {
  std::ifstream in(o.deploy_dir + "/dds/discovery-server.xml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const int port = 11900 + domain;
  const auto pos = text.find("<port>11811</port>");
  if (pos == std::string::npos) throw std::runtime_error("discovery-server.xml: no <port>11811</port>");
  text.replace(pos, 18, "<port>" + std::to_string(port) + "</port>");
  dds = (fs::path(o.work_dir) / (name + "_ds.xml")).string();
  std::ofstream(dds) << text;
  process::SpawnOptions so;
  so.output_file = (fs::path(o.work_dir) / (name + "_server.log")).string();
  so.own_group = true;
  process::Child server = process::spawn(
      {"/usr/bin/fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)}, so);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return server;
}

void stopDiscoveryServer(process::Child& server) {
  if (server.pid() <= 0) return;
  server.signalGroup(SIGINT);
  server.waitFor(std::chrono::milliseconds(5000));  // then killed and reaped by its destructor
}

json rowOf(const RunResult& r, const fs::path& out, int agents, const std::string& discovery,
           const std::string& exchange, bool& ok) {
  const json status = readJsonFile(out / "run_status.json");
  const json summary = readJsonFile(out / "summary.json");
  std::vector<double> rss;
  for (const auto& [p, mb] : r.agent_rss_mb) rss.push_back(mb);
  double rss_mean = 0;
  for (double v : rss) rss_mean += v / static_cast<double>(rss.size());
  json row = {{"n", agents}, {"discovery", discovery}, {"plan_exchange", exchange},
              {"exit_code", r.exit_code}, {"wall_s", r.wall_s},
              {"cpu_s_total", r.cpu_total_s}, {"ground_rss_mb", r.ground_rss_mb},
              {"rss_mb_per_agent", rss_mean}, {"rss_mb_max", rss.empty() ? 0.0 : *std::max_element(rss.begin(), rss.end())},
              {"agents_sampled", static_cast<int>(rss.size())}};
  ok = r.exit_code == 0 && status.is_object() && status.value("completed", false);
  if (status.is_object() && status.contains("timings")) {
    const json& t = status["timings"];
    const double startup = t.value("startup_s", 0.0), steps_wall = t.value("steps_wall_s", 0.0);
    // Steps done: every agent's rows (a run that failed midway did fewer than the scenario's).
    const int steps = agents > 0 ? status.value("telemetry_rows", 0) / agents : 0;
    row["startup_s"] = startup;
    row["steps_wall_s"] = steps_wall;
    row["steps"] = steps;
    row["steps_per_s"] = steps_wall > 0 ? steps / steps_wall : 0.0;
    row["step_latency_us"] = t["step_latency_us"];
    row["delivery_latency_us"] = t["delivery_latency_us"];
    // The steps' CPU only (start-up apart), from the 0.25 s samples.
    const double cpu_steps = cpuBetween(r, startup, startup + steps_wall);
    row["cpu_s_steps"] = cpu_steps;
    row["cpu_s_per_step"] = steps > 0 ? cpu_steps / steps : 0.0;
    row["cpu_s_startup"] = cpuBetween(r, 0, startup);
  }
  row["collisions"] = summary.is_object() ? summary.value("collisions", -1) : -1;
  row["completed"] = ok;
  return row;
}

DdsRun runOne(const E2eOptions& o, const std::string& scenario, int agents, const std::string& discovery,
              const std::string& exchange, int domain, const std::string& name, const std::string& keys_dir) {
  DdsRun run;
  const fs::path out = fs::path(o.work_dir) / name;
  fs::remove_all(out);
  std::string dds = o.deploy_dir + "/dds/loopback.xml";
  process::Child server;  // killed with its group on every way out
  if (discovery == "server") server = startDiscoveryServer(o, domain, name, dds);
  const double limit_s = 60 + 3.0 * agents;
  std::vector<std::string> argv = {
      o.bin_dir + "/skein-ground", "--spawn", "--clock", "lockstep", "--scenario", scenario, "--qos",
      o.deploy_dir + "/qos/paper_delay.xml", "--dds", dds, "--domain", std::to_string(domain), "--out",
      out.string(), "--no-plots", "--quiet", "--timeout-s", std::to_string(30 + agents),
      "--plan-exchange", exchange,
      // A loaded 2-core machine may starve one of 50 agents for seconds: the
      // benchmark measures speed, the default 3 s loss detection is tested elsewhere.
      "--heartbeat-timeout-s", "10", "--step-timeout-s", "30"};
  // The ground station's own files; --spawn gives each agent its directory beside them.
  if (!keys_dir.empty()) argv.insert(argv.end(), {"--security", keys_dir + "/ground"});
  const RunResult r = runGround(argv, fs::path(o.work_dir) / (name + ".log"), limit_s);
  stopDiscoveryServer(server);
  run.row = rowOf(r, out, agents, discovery, exchange, run.ok);
  run.row["security"] = keys_dir.empty() ? "plain" : "secure";
  if (!run.ok)
    spdlog::warn("{}: the run did not complete (exit {}): see {}", name, r.exit_code,
                 (fs::path(o.work_dir) / (name + ".log")).string());
  return run;
}

int runTool(const std::vector<std::string>& argv) {
  try {
    return process::spawn(argv).wait().code();
  } catch (const process::SpawnError& e) {
    spdlog::error("e2e: {}", e.what());
    return 127;
  }
}

std::string generateV(const E2eOptions& o, const std::string& base, int n) {
  const std::string yaml = (fs::path(o.work_dir) / ("scale_n" + std::to_string(n) + ".yaml")).string();
  const std::vector<std::string> gen = {o.bin_dir + "/skein-scenario", "--base", base, "--uavs",
                                        std::to_string(n), "--layout", "v", "--out", yaml, "--quiet"};
  if (runTool(gen) == 0) return yaml;
  spdlog::error("e2e: {} failed: no scale run with {} agents", process::commandLine(gen), n);
  return "";
}

namespace {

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
      std::snprintf(buf, sizeof buf, "  N = %d seeds %s: %d runs, %d with collisions, %d with incursions, %d not all formed, worst separation %.1f m\n",
                    r.value("n", 0), r.value("seeds", std::string("?")).c_str(), r.value("runs", 0),
                    r.value("runs_with_collisions", -1), r.value("runs_with_incursions", -1),
                    r.value("runs_not_formed", -1), num(r, "worst_min_separation_m"));
      out += buf;
    }
  }
  return out;
}

}  // namespace skein::bench
