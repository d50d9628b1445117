#pragma once
// skein-bench --e2e, the distributed part: the 5-agent lockstep DDS run of paper_arrow and the
// scale runs (N agents from skein-scenario), each `skein-ground --spawn --clock lockstep` on a
// DDS domain of its own. Fills bench.json's "dds" and "scale". Timings are noisy: a benchmark,
// never a test.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace skein::bench {

struct E2eOptions {
  std::string bin_dir;       // skein-ground, skein-agent, skein-scenario
  std::string scenarios_dir; // paper_arrow.yaml
  std::string deploy_dir;    // deploy/ (qos/, dds/)
  std::string work_dir;      // run outputs and logs
  std::vector<int> scale_n;  // agent counts of the scale runs
  std::vector<std::string> discovery{"simple", "server"};  // for every scale run
  // skein-ground --plan-exchange of every run; the first one's 5-agent runs are bench.json "dds".
  std::vector<std::string> plan_exchange{"relayed", "direct"};
  // "plain" and/or "secure": the runs also flown with DDS Security (`--security`, keys made by
  // deploy/security/make_keys.sh for each scenario), beside the plain ones. Secure scale rows use
  // simple discovery only (a discovery server has no identity of its own).
  std::vector<std::string> security{"plain", "secure"};
  int repeats = 3;           // 5-agent runs (the median is reported)
  int first_domain = 60;     // run i uses domain first_domain + i
  // The scale rows' safety over several seeds (skein-sweep, in process: the lockstep DDS runs
  // equal skein-sim bit for bit): seeds 1..safety_seeds of each N (0: none).
  int safety_seeds = 5;
  // Fleet rows (bench_fleet.cpp): N agents with the discovery server on loopback and, with
  // fleet_hosts > 0, spread over that many deploy/hosts.sh namespace hosts (skein-fleet).
  std::vector<int> fleet_n;
  int fleet_hosts = 3;
};

// Sets bench["dds"] (the first plan exchange), bench["dds_by_plan_exchange"] (plain),
// bench["dds_secure_by_plan_exchange"] (secure) and bench["scale"] (each row's "security").
void runE2e(const E2eOptions& options, nlohmann::json& bench);

// The rows of the printed table for "dds" and "scale" (empty when they are absent).
std::string formatE2e(const nlohmann::json& bench);

// Sets bench["fleet"]: per N of fleet_n, the loopback row (with "udp_floor", the plain-UDP
// floor of its fan-out, bench_udp_floor.hpp, and "step_vs_udp_floor") and the namespace row.
void runFleet(const E2eOptions& options, const std::string& arrow, int& domain, nlohmann::json& bench);
std::string formatFleet(const nlohmann::json& bench);  // "" without fleet rows

}  // namespace skein::bench
