#include "ground_spawn.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>

namespace skein::ground {

namespace {

std::string describe(int status) {
  char buf[96];
  if (WIFEXITED(status)) {
    std::snprintf(buf, sizeof buf, "exited with status %d", WEXITSTATUS(status));
  } else if (WIFSIGNALED(status)) {
    std::snprintf(buf, sizeof buf, "killed by signal %d (%s)", WTERMSIG(status),
                  strsignal(WTERMSIG(status)));
  } else {
    std::snprintf(buf, sizeof buf, "ended (status 0x%x)", status);
  }
  return buf;
}

std::mutex g_output_mutex;

}  // namespace

AgentProcesses::~AgentProcesses() {
  stopAll(std::chrono::milliseconds(2000));
}

void AgentProcesses::spawn(int id, const std::string& exe, const std::vector<std::string>& args) {
  std::lock_guard<std::mutex> lock(m_);
  if (wake_[0] < 0 && pipe2(wake_, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  // Everything the child needs is prepared before fork (only async-signal-safe calls after it).
  std::vector<std::string> storage;
  storage.push_back(exe);
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);

  // vfork: no copy of the ground station's page tables (fork of this multi-threaded, DDS-sized
  // process cost ~50 ms each on a paravirtualised VM: seconds for 50 agents). The child only
  // makes system calls on prepared data until exec or _exit.
  const pid_t pid = vfork();
  if (pid < 0) {
    close(out[0]);
    close(out[1]);
    if (devnull >= 0) close(devnull);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // The child: dies with the ground station, even when that one is SIGKILLed.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    // Default dispositions and an empty mask for the agent (exec keeps the mask; the
    // dispositions of caught signals reset, ignored ones would stay ignored).
    struct sigaction dfl{};
    dfl.sa_handler = SIG_DFL;
    for (int sig : {SIGINT, SIGTERM, SIGCHLD, SIGPIPE}) sigaction(sig, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    execv(argv[0], argv.data());
    const char msg[] = "skein-ground: cannot execute the agent\n";
    ssize_t ignored = write(STDERR_FILENO, msg, sizeof msg - 1);
    (void)ignored;
    _exit(127);
  }
  close(out[1]);
  if (devnull >= 0) close(devnull);
  children_.push_back({id, pid, out[0], true});
}

void AgentProcesses::startForwarding() {
  std::lock_guard<std::mutex> lock(m_);
  if (forwarder_.joinable() || children_.empty()) return;
  forwarder_ = std::thread([this] { forward(); });
}

void AgentProcesses::forward() {
  std::vector<pollfd> fds;
  std::vector<int> ids;
  std::map<int, std::string> partial;
  {
    std::lock_guard<std::mutex> lock(m_);
    for (const Child& c : children_) {
      fds.push_back({c.fd, POLLIN, 0});
      ids.push_back(c.id);
    }
  }
  fds.push_back({wake_[0], POLLIN, 0});
  auto emit = [&](int id, const std::string& line) {
    std::lock_guard<std::mutex> lock(g_output_mutex);
    std::fprintf(stderr, "uav %d | %s\n", id, line.c_str());
    std::fflush(stderr);
  };
  int open_fds = static_cast<int>(fds.size()) - 1;
  bool quit = false;
  while (open_fds > 0) {
    if (poll(fds.data(), fds.size(), quit ? 0 : -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds.back().revents) quit = true;  // asked to stop: drain what is there, then leave
    bool any = false;
    for (std::size_t i = 0; i + 1 < fds.size(); ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n <= 0) {
        if (!partial[ids[i]].empty()) emit(ids[i], partial[ids[i]]);
        partial[ids[i]].clear();
        fds[i].fd = -1;
        --open_fds;
        continue;
      }
      any = true;
      std::string& acc = partial[ids[i]];
      acc.append(buf, static_cast<std::size_t>(n));
      std::size_t pos;
      while ((pos = acc.find('\n')) != std::string::npos) {
        emit(ids[i], acc.substr(0, pos));
        acc.erase(0, pos + 1);
      }
    }
    if (quit && !any) break;
  }
  for (auto& [id, rest] : partial)
    if (!rest.empty()) emit(id, rest);
}

std::vector<ChildExit> AgentProcesses::reapLocked(bool block) {
  std::vector<ChildExit> out;
  for (Child& c : children_) {
    if (!c.running) continue;
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, block ? 0 : WNOHANG);
    if (r == c.pid || (r < 0 && errno == ECHILD)) {
      c.running = false;
      ChildExit e;
      e.id = c.id;
      e.pid = c.pid;
      e.how = r == c.pid ? describe(status) : "vanished";
      e.success = r == c.pid && WIFEXITED(status) && WEXITSTATUS(status) == 0;
      out.push_back(e);
    }
  }
  return out;
}

std::vector<ChildExit> AgentProcesses::reap() {
  std::lock_guard<std::mutex> lock(m_);
  return reapLocked(false);
}

bool AgentProcesses::waitAll(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(m_);
      reapLocked(false);
      bool any = false;
      for (const Child& c : children_) any = any || c.running;
      if (!any) return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void AgentProcesses::stopAll(std::chrono::milliseconds grace) {
  {
    std::lock_guard<std::mutex> lock(m_);
    reapLocked(false);
    for (const Child& c : children_)
      if (c.running) kill(c.pid, SIGTERM);
  }
  if (!waitAll(grace)) {
    std::lock_guard<std::mutex> lock(m_);
    for (const Child& c : children_)
      if (c.running) {
        std::fprintf(stderr, "skein-ground: UAV %d (pid %d) did not stop: SIGKILL\n", c.id, c.pid);
        kill(c.pid, SIGKILL);
      }
    reapLocked(true);
  }
  // The children are gone; their pipes are at EOF once the output is read.
  if (forwarder_.joinable()) {
    if (wake_[1] >= 0) {
      const char x = 'q';
      ssize_t ignored = write(wake_[1], &x, 1);
      (void)ignored;
    }
    forwarder_.join();
  }
  std::lock_guard<std::mutex> lock(m_);
  for (Child& c : children_)
    if (c.fd >= 0) {
      close(c.fd);
      c.fd = -1;
    }
  for (int& fd : wake_)
    if (fd >= 0) {
      close(fd);
      fd = -1;
    }
}

int AgentProcesses::running() const {
  std::lock_guard<std::mutex> lock(m_);
  int n = 0;
  for (const Child& c : children_) n += c.running ? 1 : 0;
  return n;
}

pid_t AgentProcesses::pidOf(int id) const {
  std::lock_guard<std::mutex> lock(m_);
  for (const Child& c : children_)
    if (c.id == id) return c.pid;
  return -1;
}

}  // namespace skein::ground
