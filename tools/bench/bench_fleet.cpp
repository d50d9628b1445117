// skein-bench --e2e's fleet rows: N agents lockstep with the discovery server, on one loopback
// (skein-ground --spawn) and spread over deploy/hosts.sh namespace hosts (skein-fleet --mode
// netns: the ground station and the server on h1, the agents on h2..), beside the plain-UDP
// floor of the same fan-out.
#include "bench_fleet.hpp"

#include <spdlog/spdlog.h>

#include <csignal>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bench_dds_floor.hpp"
#include "bench_runs.hpp"
#include "bench_udp_floor.hpp"
#include "skein/eval/log_columns.hpp"
#include "skein/results/run_output.hpp"
#include "skein/scenario/scenario.hpp"

namespace skein::bench {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kPrefix = "skbf";  // hosts.sh --prefix of the bench's test bed
constexpr int kNet = 200;                // its addresses 10.77.200.i

int hostsScript(const E2eOptions& o, std::vector<std::string> args) {
  args.insert(args.begin(), o.deploy_dir + "/hosts.sh");
  return runTool(args);
}

// The median of log.csv's solve_us column: the solve time the UDP floor's processes spin for.
double medianSolveUs(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  if (!std::getline(in, line)) return 0;
  int col = -1, i = 0;
  std::stringstream header(line);
  for (std::string c; std::getline(header, c, ','); ++i)
    if (c == columnName(LogColumn::kSolveUs)) col = i;
  std::vector<double> v;
  while (col >= 0 && std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (int j = 0; j <= col && std::getline(row, cell, ','); ++j) {
    }
    if (!cell.empty()) v.push_back(std::stod(cell));
  }
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// deploy/dds/hosts-discovery-server.xml, the profile shipped for a fleet over several hosts
// (UDP only, ticks to a multicast group), pointed at this bed's server as its comments say.
std::string crossHostServerProfile(const E2eOptions& o, const std::string& address, int port, const fs::path& file) {
  std::ifstream in(o.deploy_dir + "/dds/hosts-discovery-server.xml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string server = "<address>10.77.77.5</address>", server_port = "<port>11811</port>";
  if (text.find(server) == std::string::npos || text.find(server_port) == std::string::npos)
    throw std::runtime_error(o.deploy_dir + "/dds/hosts-discovery-server.xml: no " + server + " or " + server_port);
  text.replace(text.find(server), server.size(), "<address>" + address + "</address>");
  text.replace(text.find(server_port), server_port.size(), "<port>" + std::to_string(port) + "</port>");
  std::ofstream(file) << text;
  return file.string();
}

// The fleet file of a netns row: h1 the ground station and the discovery server, the UAVs dealt
// round-robin over h2..h(hosts+1).
std::string fleetFile(const E2eOptions& o, const std::string& scenario, int domain, const std::string& dds,
                      const fs::path& out, const fs::path& file) {
  const std::vector<UavSpec> uavs = loadScenario(scenario).uavs;
  std::vector<std::string> ids(static_cast<std::size_t>(o.fleet_hosts));
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    std::string& list = ids[i % ids.size()];
    list += (list.empty() ? "" : ", ") + std::to_string(uavs[i].id);
  }
  std::ostringstream f;
  f << "scenario: " << scenario << "\nrun_id: " << 7000 + domain << "\ndomain: " << domain << "\ntransport: " << dds
    << "\nqos: " << o.deploy_dir << "/qos/paper_delay.xml\nagent_args: [--quiet]\n"
    << "ground: {host: h1, out: " << out.string() << ", args: [--no-plots, --quiet, --timeout-s, '"
    << 30 + uavs.size() << "', --heartbeat-timeout-s, '10', --step-timeout-s, '30']}\n"
    << "discovery_server: {host: h1, address: 10.77." << kNet << ".1, port: " << 11900 + domain << "}\n"
    << "hosts:\n  - {name: h1}\n";
  for (std::size_t h = 0; h < ids.size(); ++h) f << "  - {name: h" << h + 2 << ", uavs: [" << ids[h] << "]}\n";
  std::ofstream(file) << f.str();
  return file.string();
}

// One netns row, or null when namespaces cannot be made here (logged). The test bed is removed
// on every way out.
json runNetns(const E2eOptions& o, const std::string& scenario, int n, int domain) {
  if (hostsScript(o, {"check", "--prefix", kPrefix}) != 0) {
    spdlog::warn("e2e: deploy/hosts.sh check: no namespaces here, no fleet row over hosts");
    return nullptr;
  }
  struct Bed {
    const E2eOptions& o;
    ~Bed() { hostsScript(o, {"down", "--prefix", kPrefix}); }
  } bed{o};
  hostsScript(o, {"down", "--prefix", kPrefix});
  if (hostsScript(o, {"up", "--prefix", kPrefix, "--hosts", std::to_string(o.fleet_hosts + 1), "--net",
                      std::to_string(kNet)}) != 0)
    return nullptr;
  const std::string name = "fleet_n" + std::to_string(n) + "_hosts" + std::to_string(o.fleet_hosts);
  const fs::path work(o.work_dir), out = work / name;
  fs::remove_all(out);
  const std::string dds = crossHostServerProfile(o, "10.77." + std::to_string(kNet) + ".1", 11900 + domain,
                                                 work / (name + "_ds.xml"));
  const std::string fleet = fleetFile(o, scenario, domain, dds, out, work / (name + ".yaml"));
  spdlog::info("e2e: fleet N = {} over {} namespace hosts, server discovery (domain {})", n, o.fleet_hosts, domain);
  const RunResult r = runGround({o.bin_dir + "/skein-fleet", "--fleet", fleet, "--mode", "netns", "--netns-prefix",
                                 kPrefix, "--logs", (work / (name + "_logs")).string(), "--quiet"},
                                work / (name + ".log"), 60 + 3.0 * n);
  bool ok = false;
  json row = rowOf(r, out, n, "server", "relayed", ok);
  if (!ok) spdlog::warn("{}: the run did not complete (exit {})", name, r.exit_code);
  return row;
}

}  // namespace

void runFleet(const E2eOptions& o, const std::string& arrow, int& domain, json& bench) {
  json rows = json::array();
  for (int n : o.fleet_n) {
    const std::string yaml = generateV(o, arrow, n);
    if (yaml.empty()) continue;
    const std::string name = "fleet_n" + std::to_string(n) + "_loopback";
    spdlog::info("e2e: fleet N = {} on loopback, server discovery (domain {})", n, domain);
    DdsRun one = runOne(o, yaml, n, "server", "relayed", domain++, name);
    one.row["hosts"] = 1;
    // The floor of the same fan-out, its processes spinning for this run's median solve.
    const double solve_us = medianSolveUs(fs::path(o.work_dir) / name / "log.csv");
    one.row["solve_p50_us"] = solve_us;
    const json floor = measureUdpFloor(o.bin_dir + "/skein-bench", n, solve_us, 400);
    one.row["udp_floor"] = floor;
    const int steps = one.row.value("steps", 0);
    if (floor.is_object() && steps > 0) {
      const double step_us = 1e6 * one.row.value("steps_wall_s", 0.0) / steps;
      one.row["step_us"] = step_us;
      one.row["step_vs_udp_floor"] = step_us / floor["step_p50_us"].get<double>();
    }
#ifdef SKEIN_BENCH_DDS_FLOOR
    // The Fast DDS floor of the same fan-out (the run's profiles, a server of its own): what of the
    // step is the middleware's.
    {
      DdsFloorSetup setup;
      setup.self = o.bin_dir + "/skein-bench";
      setup.qos_file = o.deploy_dir + "/qos/paper_delay.xml";
      setup.domain = domain++;
      const ControllerParams controller = loadScenario(yaml).controller;
      setup.plan_length = controller.planLength();
      setup.reference_steps = controller.horizon;
      setup.n = n;
      process::Child server = startDiscoveryServer(o, setup.domain, name + "_dds_floor", setup.dds_file);
      const json dds_floor = measureDdsFloor(setup, n, solve_us, 400);
      stopDiscoveryServer(server);
      one.row["dds_floor"] = dds_floor;
      if (dds_floor.is_object() && one.row.contains("step_us")) {
        one.row["step_vs_dds_floor"] = one.row["step_us"].get<double>() / dds_floor["step_p50_us"].get<double>();
        if (floor.is_object())
          one.row["dds_floor_vs_udp_floor"] =
              dds_floor["step_p50_us"].get<double>() / floor["step_p50_us"].get<double>();
      }
    }
#endif
    rows.push_back(one.row);
    if (o.fleet_hosts <= 0) continue;
    json spread = runNetns(o, yaml, n, domain++);
    if (!spread.is_null()) {
      spread["hosts"] = o.fleet_hosts;
      rows.push_back(spread);
    }
  }
  bench["fleet"] = rows;
}

std::string formatFleet(const json& bench) {
  if (!bench.contains("fleet") || !bench["fleet"].is_array() || bench["fleet"].empty()) return "";
  std::string out = "fleet rows (lockstep, relayed plans, discovery server):\n";
  char buf[400];
  std::snprintf(buf, sizeof buf, "%5s %5s %8s %9s %10s %10s %10s %9s %12s %9s %12s %9s %4s\n", "n", "hosts",
                "wall_s", "startup_s", "step_us", "cpu_ms/st", "rss_mb/ag", "collide", "udp_floor_us", "x_floor",
                "dds_floor_us", "x_dds", "ok");
  out += buf;
  for (const json& r : bench["fleet"]) {
    const json floor = r.value("udp_floor", json()), dds_floor = r.value("dds_floor", json());
    std::snprintf(buf, sizeof buf, "%5d %5d %8.2f %9.2f %10.0f %10.2f %10.1f %9d %12.0f %9.2f %12.0f %9.2f %4s\n",
                  r.value("n", 0),
                  r.value("hosts", 1), r.value("wall_s", 0.0), r.value("startup_s", 0.0),
                  r.value("steps", 0) > 0 ? 1e6 * r.value("steps_wall_s", 0.0) / r.value("steps", 1) : 0.0,
                  1e3 * r.value("cpu_s_per_step", 0.0), r.value("rss_mb_per_agent", 0.0), r.value("collisions", -1),
                  floor.is_object() ? floor.value("step_p50_us", 0.0) : 0.0, r.value("step_vs_udp_floor", 0.0),
                  dds_floor.is_object() ? dds_floor.value("step_p50_us", 0.0) : 0.0, r.value("step_vs_dds_floor", 0.0),
                  r.value("completed", false) ? "yes" : "NO");
    out += buf;
  }
  return out;
}

}  // namespace skein::bench
