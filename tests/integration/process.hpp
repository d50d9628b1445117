#pragma once
// Child processes for the integration tests: each one in its own process group, its output in a
// log file, killed (the whole group) and reaped by the destructor whatever the test's outcome.
// The test process is a child subreaper, so agents orphaned by a killed ground station come back
// to it and sweepOrphans() kills and reaps them too.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "skein/process/process.hpp"

namespace skein::test {

class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::filesystem::path& log)
      : log_(log), child_(process::spawn(argv, options(log))) {}
  ~Process() { killGroup(); }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return child_.pid(); }
  bool running() { return child_.running(); }
  // Exit code (or 128 + signal), or nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto exit = child_.waitFor(timeout);
    return exit ? std::optional<int>(exit->code()) : std::nullopt;
  }
  std::optional<int> code() {
    const auto exit = child_.tryWait();
    return exit ? std::optional<int>(exit->code()) : std::nullopt;
  }
  void signal(int sig) { child_.signal(sig); }
  // SIGKILL to the whole group (the ground station's spawned agents are in it), then reap.
  void killGroup() {
    child_.signalGroup(SIGKILL);
    child_.wait();
  }
  std::string output() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  static process::SpawnOptions options(const std::filesystem::path& log) {
    process::SpawnOptions o;
    o.output_file = log.string();
    o.own_group = true;
    return o;
  }
  std::filesystem::path log_;
  process::Child child_;
};

// Pids of live processes whose parent is `parent` (zombies excluded).
inline std::vector<pid_t> childrenOf(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && state != 'Z') out.push_back(static_cast<pid_t>(std::stoi(name)));
  }
  return out;
}

// Whether `pid` is gone (or a zombie).
inline bool gone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}

// Kills and reaps every child of this process (orphans reparented to us included); returns
// how many there were.
inline int sweepOrphans() {
  const auto kids = childrenOf(::getpid());
  for (pid_t p : kids) ::kill(p, SIGKILL);
  int st = 0;
  for (pid_t p : kids) ::waitpid(p, &st, 0);
  return static_cast<int>(kids.size());
}

// Waits up to timeout for the orphans reparented to this process (e.g. the agents of a killed
// ground station, which die with their parent a moment later) to exit, reaping them; returns
// how many are still alive. Call it only once every Process child has been waited for.
inline int awaitOrphans(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int st = 0;
    while (::waitpid(-1, &st, WNOHANG) > 0) {
    }
    const auto kids = childrenOf(::getpid());
    if (kids.empty() || std::chrono::steady_clock::now() >= end) return static_cast<int>(kids.size());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace skein::test
