#pragma once
// skein-bench's child processes, measured: wall time, CPU and peak resident memory.
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace skein::bench {

struct RunResult {
  int exit_code = -1;
  double wall_s = 0;
  double cpu_total_s = 0;                         // the ground station and every agent, whole run
  std::vector<std::pair<double, double>> cpu_at;  // (seconds since launch, CPU seconds so far)
  std::map<int, double> agent_rss_mb;             // pid -> peak RSS of each skein-agent
  double ground_rss_mb = 0;
};

// Runs skein-ground (which spawns the agents), or skein-fleet (which starts the ground station and
// the agents), in a process group of its own, sampling the CPU of it and all its descendants and
// the peak RSS of each skein-agent and skein-ground every 0.25 s. After `limit_s` the whole group is stopped;
// nothing of the group is left when this returns.
RunResult runGround(const std::vector<std::string>& argv, const std::filesystem::path& log, double limit_s);

// CPU seconds of the group between two moments since launch, from the samples.
double cpuBetween(const RunResult& r, double from_s, double to_s);

struct ChildRun {
  int exit_code = -1;
  double wall_s = 0;
  double max_rss_mb = 0;  // of the largest descendant reaped (ru_maxrss of children)
  double cpu_s = 0;       // user + system of all reaped descendants
};

// Runs a command and waits for it; resource use of the whole reaped subtree.
ChildRun runChild(const std::vector<std::string>& argv, const std::filesystem::path& log);

}  // namespace skein::bench
