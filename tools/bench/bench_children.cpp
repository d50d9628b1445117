#include "bench_children.hpp"

#include <dirent.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "skein/process/process.hpp"

namespace skein::bench {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// /proc/<pid>/stat: the command name, parent pid and CPU seconds (user + system).
bool readStat(int pid, std::string& comm, int& ppid, double& cpu_s) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(f, text)) return false;
  const auto open = text.find('('), close = text.rfind(')');  // the command may hold spaces
  if (open == std::string::npos || close == std::string::npos) return false;
  comm = text.substr(open + 1, close - open - 1);
  std::istringstream in(text.substr(close + 2));
  std::string field;
  std::vector<std::string> v;
  while (in >> field) v.push_back(field);
  if (v.size() < 13) return false;  // state ppid ... utime(12) stime(13), counted from state
  ppid = std::stoi(v[1]);
  static const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  cpu_s = (std::stod(v[11]) + std::stod(v[12])) / tick;
  return true;
}

// Peak resident set (VmHWM) of a process, in MB; 0 when gone.
double peakRssMb(int pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

struct ProcInfo {
  std::string comm;
  int ppid = 0;
  double cpu_s = 0;
};

// One 0.25 s sample: the CPU so far of `pid` and all its descendants (skein-ground's agents, or
// skein-fleet's ground station, agents and discovery server, also inside namespaces), and the
// peak RSS of each skein-agent and of skein-ground, told by their command names.
void sample(int pid, double t, RunResult& r) {
  std::map<int, ProcInfo> procs;
  if (DIR* d = opendir("/proc")) {
    while (dirent* e = readdir(d)) {
      const int p = std::atoi(e->d_name);
      ProcInfo info;
      if (p > 0 && readStat(p, info.comm, info.ppid, info.cpu_s)) procs[p] = info;
    }
    closedir(d);
  }
  std::set<int> tree = {pid};
  for (bool grew = true; grew;) {  // parents before children is not guaranteed by pid order
    grew = false;
    for (const auto& [p, info] : procs)
      if (!tree.count(p) && tree.count(info.ppid)) grew = tree.insert(p).second;
  }
  double cpu = 0;
  for (int p : tree) {
    const auto it = procs.find(p);
    if (it == procs.end()) continue;
    cpu += it->second.cpu_s;
    if (it->second.comm == "skein-agent") {
      const double rss = peakRssMb(p);
      if (rss > 0) r.agent_rss_mb[p] = std::max(r.agent_rss_mb[p], rss);
    } else if (it->second.comm == "skein-ground") {
      r.ground_rss_mb = std::max(r.ground_rss_mb, peakRssMb(p));
    }
  }
  r.cpu_at.emplace_back(t, cpu);
}

}  // namespace

RunResult runGround(const std::vector<std::string>& argv, const fs::path& log, double limit_s) {
  RunResult r;
  const auto t0 = Clock::now();
  process::SpawnOptions o;
  o.output_file = log.string();
  o.own_group = true;
  process::Child ground;
  try {
    ground = process::spawn(argv, o);
  } catch (const process::SpawnError& e) {
    spdlog::error("{}", e.what());
    r.exit_code = 127;  // as a shell reports a program it cannot run
    return r;
  }
  bool killed = false;
  for (;;) {
    const std::optional<process::Exit> exit = ground.tryWait();
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    if (exit) {
      r.wall_s = t;
      r.exit_code = exit->code();
      r.cpu_total_s = exit->cpuSeconds();
      break;
    }
    sample(ground.pid(), t, r);
    if (!killed && t > limit_s) {
      spdlog::warn("{} still running after {:.0f} s: stopping it", log.string(), limit_s);
      ground.signalGroup(SIGTERM);
      killed = true;
    } else if (killed && t > limit_s + 3) {
      ground.signalGroup(SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ground.signalGroup(SIGKILL);  // whatever of the group is left (normally nothing)
  return r;
}

double cpuBetween(const RunResult& r, double from_s, double to_s) {
  auto at = [&](double t) {
    double v = 0;
    for (const auto& [ts, cpu] : r.cpu_at)
      if (ts <= t) v = cpu;
    return v;
  };
  return std::max(0.0, at(to_s) - at(from_s));
}

ChildRun runChild(const std::vector<std::string>& argv, const fs::path& log) {
  ChildRun r;
  const auto t0 = Clock::now();
  process::SpawnOptions o;
  o.output_file = log.string();
  try {
    const process::Exit exit = process::spawn(argv, o).wait();
    r.exit_code = WIFEXITED(exit.status) ? WEXITSTATUS(exit.status) : -1;
    r.cpu_s = exit.cpuSeconds();
  } catch (const process::SpawnError& e) {
    spdlog::error("{}", e.what());
    r.exit_code = 127;  // as a shell reports a program it cannot run
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  rusage rc{};
  getrusage(RUSAGE_CHILDREN, &rc);
  r.max_rss_mb = static_cast<double>(rc.ru_maxrss) / 1024.0;
  return r;
}

}  // namespace skein::bench
