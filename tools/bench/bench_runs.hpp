#pragma once
// The DDS runs of skein-bench --e2e, shared by the one-machine rows (bench_e2e.cpp) and the fleet
// rows (bench_fleet.cpp): one measured lockstep run, its bench.json row, its discovery server.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_children.hpp"
#include "bench_e2e_options.hpp"
#include "skein/process/process.hpp"

namespace skein::bench {

struct DdsRun {
  nlohmann::json row;  // what bench.json gets
  bool ok = false;
};

// A discovery server of the run's own (its port from the domain) and a copy of the profile
// that points at it, written to `dds`.
process::Child startDiscoveryServer(const E2eOptions& o, int domain, const std::string& name, std::string& dds);
// Ends it with SIGINT, the signal on which fast-discovery-server removes its shared-memory segments
// (SIGTERM leaves them in /dev/shm), and reaps it.
void stopDiscoveryServer(process::Child& server);

// bench.json's row of a run, from what it measured and wrote (`ok`: it completed).
nlohmann::json rowOf(const RunResult& r, const std::filesystem::path& out, int agents, const std::string& discovery,
                     const std::string& exchange, bool& ok);

// One lockstep run of `scenario` with `agents` agents spawned by skein-ground on loopback;
// `discovery` "simple" or "server"; `exchange` "relayed" or "direct"; secure with `keys_dir`.
DdsRun runOne(const E2eOptions& o, const std::string& scenario, int agents, const std::string& discovery,
              const std::string& exchange, int domain, const std::string& name, const std::string& keys_dir = "");

// A program of the bench's own, waited for; its output is ours. Its exit code (127 when it
// could not be started, logged).
int runTool(const std::vector<std::string>& argv);

// skein-scenario's V of n UAVs from `base`, in the work folder; "" when it failed (logged).
std::string generateV(const E2eOptions& o, const std::string& base, int n);

}  // namespace skein::bench
