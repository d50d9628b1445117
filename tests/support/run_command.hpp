#pragma once
// Runs a program for the CLI tests (from an argument vector, no shell) and captures its exit code
// and its stdout + stderr, interleaved as written. A program that hangs is killed (its whole
// process group) after a timeout and the test fails saying so, so that it cannot hang the suite.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <string>
#include <vector>

#include "skein/process/process.hpp"

namespace skein::test {

struct CommandResult {
  int exit_code = -1;  // 128 + the signal when killed; 127 when it could not be started
  std::string output;
  bool timed_out = false;  // killed after the timeout (exit_code 128 + SIGKILL)
};

// Reads `fd` to EOF or until `deadline`; false on the deadline.
inline bool readUntil(int fd, std::chrono::steady_clock::time_point deadline, std::string& out) {
  char buf[4096];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno != EINTR) return true;
    if (ready <= 0) continue;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) out.append(buf, static_cast<std::size_t>(n));
    if (n == 0 || (n < 0 && errno != EINTR)) return true;
  }
}

// `working_dir`: where the program runs ("": ours). `timeout`: how long it may run.
inline CommandResult runCommand(const std::vector<std::string>& argv, const std::string& working_dir = "",
                                std::chrono::seconds timeout = std::chrono::seconds(300)) {
  CommandResult r;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return r;
  process::SpawnOptions o;
  o.output_fd = fds[1];
  o.working_dir = working_dir;
  o.own_group = true;  // a timeout kills whatever the program started, too
  process::Child child;
  try {
    child = process::spawn(argv, o);
  } catch (const process::SpawnError& e) {
    ::close(fds[0]);
    ::close(fds[1]);
    r.exit_code = 127;
    r.output = e.what();
    return r;
  }
  // Ours closed, the read end sees EOF once the child (and whatever it started) closed its copies.
  ::close(fds[1]);
  r.timed_out = !readUntil(fds[0], std::chrono::steady_clock::now() + timeout, r.output);
  ::close(fds[0]);
  if (r.timed_out) {
    child.signalGroup(SIGKILL);
    ADD_FAILURE() << process::commandLine(argv) << ": still running after " << timeout.count()
                  << " s, killed; its output:\n"
                  << r.output;
  }
  r.exit_code = child.wait().code();
  return r;
}

}  // namespace skein::test
