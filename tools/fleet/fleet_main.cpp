// skein-fleet: starts the ground station and the agents of one run as a fleet file places them
// (skein/fleet.hpp): on this machine (--mode local), in deploy/hosts.sh namespaces (--mode netns)
// or on other machines over ssh (--mode ssh; --dry-run prints the commands and runs nothing).
// It returns the ground station's exit code, having stopped everything it started.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>

#include "fleet_launch.hpp"
#include "skein/process/cli.hpp"
#include "skein/fleet/fleet.hpp"
#include "skein/fleet/fleet_commands.hpp"
#include "skein/scenario/scenario.hpp"

namespace {

namespace fs = std::filesystem;
using namespace skein::fleet;

struct Cli {
  std::string fleet_file;
  std::string mode = "local";
  bool dry_run = false;
  std::string log_dir;
  LaunchSettings launch;
  LaunchOptions options;
  bool quiet = false;
};

void addOptions(CLI::App& app, Cli& c) {
  app.add_option("--fleet", c.fleet_file, "Fleet file (YAML: hosts, their UAV ids, transport, domain, run id)")
      ->required();
  app.add_option("--mode", c.mode,
                 "local: every process here, on loopback; netns: each host's processes in its "
                 "deploy/hosts.sh namespace; ssh: each on its host over ssh")
      ->check(CLI::IsMember({"local", "netns", "ssh"}))
      ->capture_default_str();
  app.add_flag("--dry-run", c.dry_run, "Print every command it would run (one per line, shell-quoted) and run nothing");
  app.add_option("--logs", c.log_dir, "Folder of the processes' output, one <role>.log each (default skein-fleet-<run id>)");
  app.add_option("--hosts-script", c.launch.hosts_script, "netns: the test bed script")->capture_default_str();
  app.add_option("--netns-prefix", c.launch.netns_prefix, "netns: the test bed's deploy/hosts.sh --prefix");
  app.add_option("--ssh-option", c.launch.ssh_options,
                 "ssh: one more ssh argument before the target, repeatable (--ssh-option=-i --ssh-option=KEY)");
  app.add_option("--agent-grace-s", c.options.agent_grace_s,
                 "After the ground station's end: how long the agents may take to leave by themselves")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--stop-grace-s", c.options.stop_grace_s,
                 "After SIGINT/SIGTERM/SIGHUP: how long the ground station may take to end its run")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  app.add_flag("--quiet,-q", c.quiet, "Only print warnings and errors");
}

LaunchMode modeOf(const std::string& m) {
  return m == "ssh" ? LaunchMode::kSsh : m == "netns" ? LaunchMode::kNetns : LaunchMode::kLocal;
}

// The scenario's ids against the fleet's, when the scenario is readable here (in ssh mode it
// may exist on the ground station's host only).
void checkScenario(const Fleet& fleet, LaunchMode mode) {
  if (mode == LaunchMode::kSsh && !fs::exists(fleet.scenario)) {
    spdlog::info("{} is not on this machine: the UAV ids are not checked against it", fleet.scenario);
    return;
  }
  std::vector<int> ids;
  for (const skein::UavSpec& u : skein::loadScenario(fleet.scenario).uavs) ids.push_back(u.id);
  checkFleetAgainstScenario(fleet, ids);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skein-fleet: starts the ground station and the agents of one run on the hosts of a fleet file, "
               "waits for the ground station and returns its exit code"};
  Cli c;
  c.launch.hosts_script = SKEIN_DEPLOY_DIR "/hosts.sh";
  addOptions(app, c);
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;
  // Messages on stderr: stdout is --dry-run's commands only.
  spdlog::set_default_logger(spdlog::stderr_color_mt("skein-fleet"));
  if (c.quiet) spdlog::set_level(spdlog::level::warn);
  c.launch.mode = modeOf(c.mode);
  c.launch.own_bin_dir = fs::canonical("/proc/self/exe").parent_path().string();
  if (c.launch.mode == LaunchMode::kNetns && c.launch.netns_prefix.empty()) {
    spdlog::error("--mode netns needs --netns-prefix (the test bed's deploy/hosts.sh --prefix)");
    return skein::kExitBadInput;
  }
  std::vector<LaunchCommand> commands;
  Fleet fleet;
  try {
    fleet = loadFleetFile(c.fleet_file);
    checkScenario(fleet, c.launch.mode);
    commands = fleetCommands(fleet, c.launch);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return skein::kExitBadInput;
  }
  if (c.dry_run) {
    for (const LaunchCommand& cmd : commands)
      std::printf("# %s on %s\n%s\n", cmd.role.c_str(), cmd.host.c_str(), shellLine(cmd.argv).c_str());
    return skein::kExitOk;
  }
  c.options.log_dir = c.log_dir.empty() ? "skein-fleet-" + std::to_string(fleet.run_id) : c.log_dir;
  return launchFleet(commands, c.options);
}
