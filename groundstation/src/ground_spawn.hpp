#pragma once
// skein-ground --spawn: the local harness. Starts the agents as child processes, forwards their
// output line by line prefixed with their id, and stops and reaps them on every exit path (the
// destructor; PR_SET_PDEATHSIG covers the ground station being killed).
#include <sys/types.h>

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "skein/process/process.hpp"

namespace skein::ground {

struct ChildExit {
  int id = 0;
  pid_t pid = 0;
  std::string how;  // "exited with status 1", "killed by signal 9 (Killed)"
  bool success = false;
};

class AgentProcesses {
 public:
  AgentProcesses() = default;
  ~AgentProcesses();
  AgentProcesses(const AgentProcesses&) = delete;
  AgentProcesses& operator=(const AgentProcesses&) = delete;

  // Starts `exe args...` as UAV `id`. Throws std::runtime_error when it cannot be started.
  void spawn(int id, const std::string& exe, const std::vector<std::string>& args);
  // Starts forwarding the children's output (call once, after the last spawn).
  void startForwarding();
  // Children that exited since the last call (non-blocking).
  std::vector<ChildExit> reap();
  // SIGTERM to every running child, SIGKILL after `grace`, then reaps them all.
  void stopAll(std::chrono::milliseconds grace);
  // Waits up to `timeout` for every child to exit on its own; true when they all did.
  bool waitAll(std::chrono::milliseconds timeout);
  int running() const;
  pid_t pidOf(int id) const;

 private:
  struct Child {
    int id;
    process::Child process;
    int fd;  // read end of its stdout+stderr
    bool running;
  };
  void forward();
  std::vector<ChildExit> reapLocked(bool block);

  mutable std::mutex m_;
  std::vector<Child> children_;
  std::thread forwarder_;
  int wake_[2] = {-1, -1};
};

}  // namespace skein::ground
