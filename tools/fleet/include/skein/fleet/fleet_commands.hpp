#pragma once
// The command lines skein-fleet runs for a fleet, per mode: `local` (every process on this
// machine), `netns` (each host's processes inside its deploy/hosts.sh namespace) and `ssh`
// (each on its host over ssh). Pure: --dry-run prints exactly these, the launcher runs them.
#include <string>
#include <vector>

#include "skein/fleet/fleet.hpp"

namespace skein::fleet {

enum class LaunchMode { kLocal, kNetns, kSsh };
const char* toString(LaunchMode mode);

struct LaunchSettings {
  LaunchMode mode = LaunchMode::kLocal;
  std::string own_bin_dir;   // where skein-fleet is: the binaries when the fleet names no bin_dir
  std::string hosts_script;  // netns: deploy/hosts.sh
  std::string netns_prefix;  // netns: hosts.sh --prefix
  std::vector<std::string> ssh_options;  // ssh: more options before the target (-o, -i, -p ...)
};

// What runs where. `argv` is what this machine executes (ssh ... or hosts.sh run ... in front of
// the program's own command line, `program`).
struct LaunchCommand {
  std::string role;  // "discovery-server", "ground", "uav<id>": also its log file's name
  std::string host;
  int uav_id = -1;
  std::vector<std::string> program;  // the command line on the host
  std::vector<std::string> argv;     // the command line here
};

// The discovery server (if any) first, then the ground station, then the agents by host and id.
std::vector<LaunchCommand> fleetCommands(const Fleet& fleet, const LaunchSettings& settings);

// One word for a POSIX shell: as it is when it needs no quoting, else in single quotes.
std::string shellQuote(const std::string& word);
std::string shellLine(const std::vector<std::string>& argv);  // quoted words joined by spaces

}  // namespace skein::fleet
