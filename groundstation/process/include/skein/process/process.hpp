#pragma once
// Child processes, started from an argument vector (never through a shell) and owned by a Child:
// a child still running when its Child goes is killed and reaped, so that no path out of the
// caller (an exception, a failed test) leaves one behind.
#include <sys/resource.h>
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace skein::process {

// A child that could not be started; `error` is the errno (ENOENT: no such program).
struct SpawnError : std::runtime_error {
  SpawnError(const std::string& what, int error_number) : std::runtime_error(what), error(error_number) {}
  int error;
};

struct SpawnOptions {
  // The child's stdout and stderr both go to this file (created or truncated), or to output_fd
  // (say a pipe's write end); neither: ours. Its stdin is always /dev/null.
  std::string output_file;
  int output_fd = -1;
  std::vector<std::pair<std::string, std::string>> env;  // set in the child's environment
  std::string working_dir;                                // "": ours
  bool search_path = false;  // argv[0] without a '/' is looked for in PATH
  // A process group of its own: signalGroup() and the destructor then reach its descendants.
  bool own_group = false;
  // SIGTERM to the child when this process dies, even by SIGKILL (PR_SET_PDEATHSIG).
  bool die_with_parent = false;
};

// How a child ended.
struct Exit {
  int status = 0;         // as waitpid gives it
  bool vanished = false;  // reaped by someone else: how it ended is unknown
  rusage usage{};         // its resource use and that of its reaped descendants
  int code() const;       // the exit status, or 128 + the signal; 255 when vanished
  bool success() const { return !vanished && code() == 0; }
  std::string describe() const;  // "exited with status 1", "killed by signal 9 (Killed)", "vanished"
  double cpuSeconds() const;     // user + system of `usage`
};

class Child {
 public:
  Child() = default;
  // A child still running is SIGKILLed (its whole group when it has one of its own: whatever of
  // the group is left, even after the child itself ended) and reaped.
  ~Child();
  Child(Child&& other) noexcept;
  Child& operator=(Child&& other) noexcept;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  // Reaps the child if it has ended, without blocking.
  std::optional<Exit> tryWait();
  bool running() { return pid_ > 0 && !tryWait(); }
  Exit wait();  // blocks until it ends (vanished for a Child that holds none)
  // Waits up to `timeout`; nullopt when it still runs.
  std::optional<Exit> waitFor(std::chrono::milliseconds timeout);
  void signal(int sig) const;       // to the child, until it is reaped
  void signalGroup(int sig) const;  // to its group (own_group), also once the child is reaped
  // SIGTERM (to the group when it has one), SIGKILL after `grace`; reaped when this returns.
  Exit terminate(std::chrono::milliseconds grace);

 private:
  friend Child spawn(const std::vector<std::string>& argv, const SpawnOptions& options);
  void reset() noexcept;
  pid_t pid_ = -1;
  bool own_group_ = false;
  std::optional<Exit> exit_;
};

// Starts argv[0] with the arguments argv[1..]. Throws SpawnError naming the program when it
// cannot be started (not found, not executable, the output file not writable).
Child spawn(const std::vector<std::string>& argv, const SpawnOptions& options = {});

// Blocks until some child of this process has ended and returns its pid, leaving it unreaped for
// its Child; -1 when a signal interrupted the wait (errno EINTR) or there is no child (ECHILD).
pid_t waitForAnyExit();

// The words of argv joined by spaces, for log lines.
std::string commandLine(const std::vector<std::string>& argv);

}  // namespace skein::process
