#include "ground_spawn.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>

namespace skein::ground {

namespace {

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
  std::vector<std::string> argv{exe};
  argv.insert(argv.end(), args.begin(), args.end());
  process::SpawnOptions o;
  o.output_fd = out[1];
  o.die_with_parent = true;  // the agents die with the ground station, even when it is SIGKILLed
  process::Child child;
  try {
    child = process::spawn(argv, o);
  } catch (...) {
    close(out[0]);
    close(out[1]);
    throw;
  }
  close(out[1]);
  children_.push_back({id, std::move(child), out[0], true});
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
    const std::optional<process::Exit> exit = block ? c.process.wait() : c.process.tryWait();
    if (exit) {
      c.running = false;
      out.push_back({c.id, c.process.pid(), exit->describe(), exit->success()});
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
      if (c.running) c.process.signal(SIGTERM);
  }
  if (!waitAll(grace)) {
    std::lock_guard<std::mutex> lock(m_);
    for (const Child& c : children_)
      if (c.running) {
        std::fprintf(stderr, "skein-ground: UAV %d (pid %d) did not stop: SIGKILL\n", c.id, c.process.pid());
        c.process.signal(SIGKILL);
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
    if (c.id == id) return c.process.pid();
  return -1;
}

}  // namespace skein::ground
