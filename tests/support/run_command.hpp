#pragma once
// Runs a program for the CLI tests (from an argument vector, no shell) and captures its exit code
// and its stdout + stderr, interleaved as written.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <vector>

#include "skein/process.hpp"

namespace skein::test {

struct CommandResult {
  int exit_code = -1;  // 128 + the signal when killed; 127 when it could not be started
  std::string output;
};

// `working_dir`: where the program runs ("": ours).
inline CommandResult runCommand(const std::vector<std::string>& argv, const std::string& working_dir = "") {
  CommandResult r;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return r;
  process::SpawnOptions o;
  o.output_fd = fds[1];
  o.working_dir = working_dir;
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
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0) r.output.append(buf, static_cast<std::size_t>(n));
    if (n == 0 || (n < 0 && errno != EINTR)) break;
  }
  ::close(fds[0]);
  r.exit_code = child.wait().code();
  return r;
}

}  // namespace skein::test
