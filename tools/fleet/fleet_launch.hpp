#pragma once
// skein-fleet's processes: it starts a fleet's command lines (fleet_commands.hpp), waits for the
// ground station to end, and leaves nothing of what it started behind on any way out (the
// ground station's end, a child that cannot be started, SIGINT/SIGTERM/SIGHUP, an exception).
#include <string>
#include <vector>

#include "skein/fleet/fleet_commands.hpp"

namespace skein::fleet {

struct LaunchOptions {
  std::string log_dir;        // one file per process: <role>.log
  double agent_grace_s = 10;  // after the ground station's end, for the agents to leave by themselves
  double stop_grace_s = 15;   // after a signal, for the ground station to end its run and write its files
};

// Runs the commands (the discovery server, the ground station, the agents) and returns the ground
// station's exit code (1 when something could not be started).
int launchFleet(const std::vector<LaunchCommand>& commands, const LaunchOptions& options);

}  // namespace skein::fleet
