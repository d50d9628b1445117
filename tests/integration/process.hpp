#pragma once
// Child processes for the integration tests: each one in its own process group, its output in a
// log file, killed (the whole group) and reaped by the destructor whatever the test's outcome.
// The test process is a child subreaper, so agents orphaned by a killed ground station come back
// to it and sweepOrphans() kills and reaps them too.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace skein::test {

class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::filesystem::path& log) : log_(log) {
    std::vector<std::string> args = argv;
    std::vector<char*> cargv;
    for (auto& a : args) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
      const int null_in = ::open("/dev/null", O_RDONLY);
      if (null_in >= 0) ::dup2(null_in, STDIN_FILENO);
      ::execv(cargv[0], cargv.data());
      ::_exit(127);
    }
    if (pid_ > 0) ::setpgid(pid_, pid_);  // no race with the child's own call
    if (fd >= 0) ::close(fd);
  }
  ~Process() { killGroup(); }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running() {
    poll();
    return !status_.has_value();
  }
  // Exit code (or 128 + signal), or nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return code();
  }
  std::optional<int> code() const {
    if (!status_) return std::nullopt;
    if (WIFEXITED(*status_)) return WEXITSTATUS(*status_);
    if (WIFSIGNALED(*status_)) return 128 + WTERMSIG(*status_);
    return -1;
  }
  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }
  // SIGKILL to the whole group (the ground station's spawned agents are in it), then reap.
  void killGroup() {
    if (pid_ <= 0) return;
    ::kill(-pid_, SIGKILL);
    if (!status_) {
      int st = 0;
      if (::waitpid(pid_, &st, 0) == pid_) status_ = st;
    }
  }
  std::string output() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  void poll() {
    if (status_ || pid_ <= 0) return;
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) status_ = st;
    if (r < 0 && errno == ECHILD) status_ = 0xff00;  // reaped elsewhere: gone, code unknown
  }
  std::filesystem::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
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

}  // namespace skein::test
