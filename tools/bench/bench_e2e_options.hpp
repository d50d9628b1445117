#pragma once
// What skein-bench --e2e runs (bench_e2e.hpp, bench_fleet.hpp) and where: the programs, the
// scenarios, the work folder, and which DDS runs of how many agents.
#include <string>
#include <vector>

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

}  // namespace skein::bench
