#include "bench_runs.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "skein/results/run_output.hpp"

namespace skein::bench {

namespace fs = std::filesystem;
using nlohmann::json;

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

}  // namespace skein::bench
