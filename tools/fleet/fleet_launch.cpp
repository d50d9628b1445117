#include "fleet_launch.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <optional>

#include "skein/protocol/exit_codes.hpp"
#include "skein/process/process.hpp"

namespace skein::fleet {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct Running {
  const LaunchCommand* command;
  process::Child child;  // its own process group: killed with it on every way out
  std::optional<process::Exit> exit;
};

milliseconds ms(double s) { return milliseconds(static_cast<long>(s * 1000)); }

// The stop signals are taken by sigtimedwait in the wait loop, never by a handler.
sigset_t stopSignals() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
  return set;
}

// Reaps the children that ended; says so once for each.
void reapEnded(std::vector<Running>& all) {
  for (Running& r : all) {
    if (r.exit) continue;
    r.exit = r.child.tryWait();
    if (r.exit && r.exit->success()) spdlog::info("{} on {} {}", r.command->role, r.command->host, r.exit->describe());
    if (r.exit && !r.exit->success())
      spdlog::warn("{} on {} {}", r.command->role, r.command->host, r.exit->describe());
  }
}

// Every child still running: SIGTERM to its group (SIGINT to the discovery server, which removes
// its shared-memory segments only then: SIGTERM leaves ~0.5 MB in /dev/shm per run), SIGKILL after 2 s.
void stopAll(std::vector<Running>& all) {
  for (Running& r : all)
    if (!r.exit && r.child.running()) r.child.signalGroup(r.command->role == "discovery-server" ? SIGINT : SIGTERM);
  for (Running& r : all)
    if (!r.exit) {
      r.exit = r.child.terminate(milliseconds(2000));
      spdlog::info("{} on {} stopped: {}", r.command->role, r.command->host, r.exit->describe());
    }
}

// Waits until every child but the discovery server has ended, or `grace` has passed; a stop
// signal cuts the wait short.
void waitForAgents(std::vector<Running>& all, const sigset_t& stops, milliseconds grace) {
  const auto deadline = Clock::now() + grace;
  for (;;) {
    reapEnded(all);
    bool any = false;
    for (const Running& r : all) any = any || (!r.exit && r.command->role != "discovery-server");
    if (!any || Clock::now() >= deadline) return;
    const timespec tick{0, 100'000'000};
    if (sigtimedwait(&stops, nullptr, &tick) > 0) return;
  }
}

// Until the ground station ends. A first stop signal is passed on to it (it ends the run and
// writes its files), a second one or `stop_grace` later it is killed.
process::Exit waitForGround(std::vector<Running>& all, Running& ground, const sigset_t& stops,
                            const LaunchOptions& o) {
  int signalled = 0;
  Clock::time_point kill_at{};
  for (;;) {
    const timespec tick{0, 100'000'000};
    const int sig = sigtimedwait(&stops, nullptr, &tick);
    if (sig > 0 && signalled == 0) {
      spdlog::warn("skein-fleet: {}: stopping the ground station", strsignal(sig));
      signalled = sig;
      kill_at = Clock::now() + ms(o.stop_grace_s);
      ground.child.signalGroup(SIGTERM);
    } else if (sig > 0) {
      kill_at = Clock::now();
    }
    reapEnded(all);
    if (ground.exit) return *ground.exit;
    if (signalled != 0 && Clock::now() >= kill_at) {
      spdlog::warn("skein-fleet: the ground station did not end: SIGKILL");
      ground.child.signalGroup(SIGKILL);
    }
  }
}

}  // namespace

int launchFleet(const std::vector<LaunchCommand>& commands, const LaunchOptions& o) {
  const sigset_t stops = stopSignals();
  pthread_sigmask(SIG_BLOCK, &stops, nullptr);  // children start with an empty mask (process.cpp)
  std::error_code ec;
  fs::create_directories(o.log_dir, ec);
  std::vector<Running> all;
  all.reserve(commands.size());
  Running* ground = nullptr;
  for (const LaunchCommand& c : commands) {
    process::SpawnOptions so;
    so.output_file = (fs::path(o.log_dir) / (c.role + ".log")).string();
    so.own_group = true;
    so.die_with_parent = true;  // even when skein-fleet is SIGKILLed
    so.search_path = true;      // ssh, fast-discovery-server
    try {
      all.push_back({&c, process::spawn(c.argv, so), std::nullopt});
    } catch (const process::SpawnError& e) {
      spdlog::error("skein-fleet: {} on {}: {}", c.role, c.host, e.what());
      stopAll(all);
      return kExitRunFailed;
    }
    spdlog::info("{} on {} (pid {}, log {}): {}", c.role, c.host, all.back().child.pid(), so.output_file,
                 shellLine(c.argv));
  }
  for (Running& r : all)
    if (r.command->role == "ground") ground = &r;
  if (!ground) {
    stopAll(all);
    return kExitRunFailed;
  }
  const process::Exit ground_exit = waitForGround(all, *ground, stops, o);
  spdlog::info("skein-fleet: the ground station {}; waiting up to {} s for the agents", ground_exit.describe(),
               o.agent_grace_s);
  waitForAgents(all, stops, ms(o.agent_grace_s));
  stopAll(all);
  return ground_exit.code();
}

}  // namespace skein::fleet
