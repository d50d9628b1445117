#include "skein/process/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

extern char** environ;

namespace skein::process {

namespace {

// A descriptor closed when it goes out of scope.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string startError(const std::string& program, const std::string& why) {
  return "cannot start '" + program + "': " + why;
}

// The file exec is given: argv[0], or with search_path the first executable of that name in PATH
// (looked for here, not in the child, which may only make system calls).
std::string resolve(const std::string& program, bool search_path) {
  if (!search_path || program.find('/') != std::string::npos) return program;
  const char* env = std::getenv("PATH");
  const std::string path = env && *env ? env : "/usr/local/bin:/usr/bin:/bin";
  for (std::size_t from = 0; from <= path.size();) {
    std::size_t to = path.find(':', from);
    if (to == std::string::npos) to = path.size();
    const std::string dir = to > from ? path.substr(from, to - from) : ".";
    const std::string file = dir + "/" + program;
    struct stat st {};
    if (::stat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(file.c_str(), X_OK) == 0) return file;
    from = to + 1;
  }
  throw SpawnError(startError(program, std::strerror(ENOENT)), ENOENT);
}

// Our environment with `set` added (a name given there replaces ours).
std::vector<std::string> environment(const std::vector<std::pair<std::string, std::string>>& set) {
  std::vector<std::string> out;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry = *e;
    bool replaced = false;
    for (const auto& [name, value] : set) replaced = replaced || entry.rfind(name + "=", 0) == 0;
    if (!replaced) out.push_back(entry);
  }
  for (const auto& [name, value] : set) out.push_back(name + "=" + value);
  return out;
}

std::vector<char*> pointers(std::vector<std::string>& words) {
  std::vector<char*> out;
  for (std::string& w : words) out.push_back(w.data());
  out.push_back(nullptr);
  return out;
}

// All the child needs, prepared before it exists: between vfork and exec it shares our memory
// and may only make system calls.
struct Launch {
  const char* file;
  char* const* argv;
  char* const* envp;
  const char* working_dir;  // nullptr: ours
  int stdin_fd, output_fd;  // output_fd < 0: ours
  bool own_group, die_with_parent;
  pid_t parent;
  sigset_t child_mask;
  volatile int error = 0;  // set by the child when it cannot exec; read once vfork returns
};

[[noreturn]] void runChild(Launch& l) {
  if (l.own_group) ::setpgid(0, 0);
  if (l.die_with_parent) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != l.parent) ::_exit(127);  // the parent died before prctl
  }
  // Default dispositions before any signal is let through: a handler of ours run here would
  // run on our memory. These four are reset even when ignored (exec keeps ignored ones).
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  for (int sig = 1; sig < NSIG; ++sig) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    const bool reset = sig == SIGINT || sig == SIGTERM || sig == SIGCHLD || sig == SIGPIPE;
    if (old.sa_handler != SIG_DFL && (old.sa_handler != SIG_IGN || reset)) ::sigaction(sig, &dfl, nullptr);
  }
  ::sigprocmask(SIG_SETMASK, &l.child_mask, nullptr);
  ::dup2(l.stdin_fd, STDIN_FILENO);
  if (l.output_fd >= 0) {
    ::dup2(l.output_fd, STDOUT_FILENO);
    ::dup2(l.output_fd, STDERR_FILENO);
  }
  if (l.working_dir && ::chdir(l.working_dir) != 0) {
    l.error = errno;
    ::_exit(127);
  }
  ::execve(l.file, l.argv, l.envp);
  l.error = errno;
  ::_exit(127);
}

}  // namespace

int Exit::code() const {
  if (vanished) return 255;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

std::string Exit::describe() const {
  char buf[96];
  if (vanished) {
    std::snprintf(buf, sizeof buf, "vanished");
  } else if (WIFEXITED(status)) {
    std::snprintf(buf, sizeof buf, "exited with status %d", WEXITSTATUS(status));
  } else if (WIFSIGNALED(status)) {
    std::snprintf(buf, sizeof buf, "killed by signal %d (%s)", WTERMSIG(status), strsignal(WTERMSIG(status)));
  } else {
    std::snprintf(buf, sizeof buf, "ended (status 0x%x)", status);
  }
  return buf;
}

double Exit::cpuSeconds() const {
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

Child spawn(const std::vector<std::string>& argv_in, const SpawnOptions& o) {
  if (argv_in.empty() || argv_in[0].empty()) throw SpawnError("spawn: no program given", EINVAL);
  const std::string& program = argv_in[0];
  std::string file = resolve(program, o.search_path);
  std::vector<std::string> words = argv_in;
  std::vector<std::string> env_words = environment(o.env);
  const std::vector<char*> argv = pointers(words), envp = pointers(env_words);

  Fd null_in{::open("/dev/null", O_RDONLY | O_CLOEXEC)};
  if (null_in.fd < 0) throw SpawnError(startError(program, std::string("/dev/null: ") + std::strerror(errno)), errno);
  Fd log;
  if (!o.output_file.empty()) {
    log.fd = ::open(o.output_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log.fd < 0)
      throw SpawnError(startError(program, o.output_file + ": " + std::strerror(errno)), errno);
  }
  Launch l{file.c_str(), argv.data(), envp.data(), o.working_dir.empty() ? nullptr : o.working_dir.c_str(),
           null_in.fd, o.output_file.empty() ? o.output_fd : log.fd, o.own_group, o.die_with_parent,
           ::getpid(), {}};
  sigemptyset(&l.child_mask);

  // vfork, as glibc's posix_spawn does (clone with CLONE_VM | CLONE_VFORK): no copy of a large,
  // multi-threaded parent's page tables for every agent the ground station spawns. posix_spawn
  // itself cannot set PR_SET_PDEATHSIG. Our signals stay blocked until the child has reset its
  // handlers.
  sigset_t all, ours;
  sigfillset(&all);
  ::pthread_sigmask(SIG_SETMASK, &all, &ours);
  const pid_t pid = ::vfork();
  if (pid == 0) runChild(l);
  const int fork_errno = errno;
  ::pthread_sigmask(SIG_SETMASK, &ours, nullptr);
  if (pid < 0) throw SpawnError(startError(program, std::string("fork: ") + std::strerror(fork_errno)), fork_errno);
  if (o.own_group) ::setpgid(pid, pid);  // also from here: no race with a first signalGroup
  Child child;
  child.pid_ = pid;
  child.own_group_ = o.own_group;
  if (l.error != 0) {
    child.wait();
    const int e = l.error;
    throw SpawnError(startError(program, std::strerror(e)), e);
  }
  return child;
}

Child::~Child() { reset(); }

Child::Child(Child&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)), own_group_(other.own_group_), exit_(std::move(other.exit_)) {}

Child& Child::operator=(Child&& other) noexcept {
  if (this != &other) {
    reset();
    pid_ = std::exchange(other.pid_, -1);
    own_group_ = other.own_group_;
    exit_ = std::move(other.exit_);
  }
  return *this;
}

void Child::reset() noexcept {
  if (pid_ <= 0) return;
  if (own_group_) ::kill(-pid_, SIGKILL);
  if (!exit_) {
    ::kill(pid_, SIGKILL);
    wait();
  }
  pid_ = -1;
  exit_.reset();
}

std::optional<Exit> Child::tryWait() {
  if (exit_ || pid_ <= 0) return exit_;
  Exit e;
  const pid_t r = ::wait4(pid_, &e.status, WNOHANG, &e.usage);
  if (r == pid_) exit_ = e;
  if (r < 0 && errno == ECHILD) {
    e.vanished = true;
    exit_ = e;
  }
  return exit_;
}

Exit Child::wait() {
  while (!exit_ && pid_ > 0) {
    Exit e;
    const pid_t r = ::wait4(pid_, &e.status, 0, &e.usage);
    if (r == pid_) exit_ = e;
    if (r < 0 && errno != EINTR) {
      e.vanished = true;
      exit_ = e;
    }
  }
  if (exit_) return *exit_;
  Exit none;  // no child was started
  none.vanished = true;
  return none;
}

std::optional<Exit> Child::waitFor(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!tryWait()) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exit_;
}

void Child::signal(int sig) const {
  if (pid_ > 0 && !exit_) ::kill(pid_, sig);  // an unreaped zombie ignores it
}

void Child::signalGroup(int sig) const {
  if (pid_ > 0 && own_group_) ::kill(-pid_, sig);
}

Exit Child::terminate(std::chrono::milliseconds grace) {
  if (own_group_) {
    signalGroup(SIGTERM);
  } else {
    signal(SIGTERM);
  }
  if (const auto e = waitFor(grace)) return *e;
  if (own_group_) signalGroup(SIGKILL);
  signal(SIGKILL);
  return wait();
}

pid_t waitForAnyExit() {
  siginfo_t info{};
  if (::waitid(P_ALL, 0, &info, WEXITED | WNOWAIT) != 0) return -1;
  return info.si_pid;
}

std::string commandLine(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& w : argv) out += (out.empty() ? "" : " ") + w;
  return out;
}

}  // namespace skein::process
