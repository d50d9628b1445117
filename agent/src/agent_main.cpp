// skein-agent: one UAV of a distributed run. It needs nothing but its id and the DDS profiles:
// it waits for the ground station's (durable) mission, then every step reads the reference, the
// obstacle map and its neighbours' plans, runs the common/ UavAgentCore (controller + simulated
// vehicle + delay model) and publishes its plan and telemetry. The protocol is AgentSession's
// (skein/agent/session.hpp), the DDS side Agent's (agent.hpp).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <limits>

#include "skein/process/cli.hpp"
#include "skein/dds/allocator.hpp"
#include "agent.hpp"
#include "skein/dds/paths.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/security.hpp"

namespace {

using skein::kExitBadInput;
using skein::kExitRunFailed;
using skein::agent::Options;

void addOptions(CLI::App& app, Options& opt, std::string& ground) {
  app.add_option("--id", opt.id, "This UAV's id (as in the scenario's uavs)")->required()->check(CLI::NonNegativeNumber);
  app.add_option("--domain", opt.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 231));
  app.add_option("--dds", opt.dds_file, "Fast DDS participant profile file (default deploy/dds/loopback.xml)");
  app.add_option("--qos", opt.qos_file, "QoS profile file: the communication model; the mission is refused unless it flies the same "
                 "(default: the mission's, whatever it is)");
  app.add_option("--security", opt.security_dir,
                 "DIR: DDS Security (authentication, access control, encryption) with this UAV's files "
                 "from deploy/security/make_keys.sh (OUTDIR/uav<id>). Default: unsecured")
      ->check(CLI::ExistingDirectory);
  app.add_option("--run-id", opt.run_id,
                 "Join only the run of this id (skein-ground --run-id; --spawn passes its own). Default: "
                 "the first mission heard, and from then on only that run")
      ->check(CLI::Range(std::uint64_t{1}, std::numeric_limits<std::uint64_t>::max()));
  app.add_option("--ground-timeout-s", opt.ground_timeout_s,
                 "Hold this long for a ground station that went silent before giving up (exit 4), and "
                 "after the last step for its stop; "
                 "at least the mission's heartbeat timeout. A lockstep agent then waits for the next "
                 "tick: a ground station restarted with skein-ground --resume takes the run up. "
                 "Default: the heartbeat timeout (no hold)")
      ->check(CLI::Range(0.5, 86400.0));
  app.add_option("--ground", ground,
                 "The ground station's DDS participant (GUID prefix, as skein-ground prints it and writes "
                 "in run_status.json ground_participant; --spawn passes its own): the run's mission, "
                 "obstacle map, reference and ticks are taken from it only. Default: from the writer of "
                 "the first mission taken");
  app.add_flag("--quiet,-q", opt.quiet, "Only print warnings and errors");
}

// The DDS and QoS profiles (defaults from deploy/); false (logged) when one is unusable.
bool loadProfiles(Options& opt) {
  using namespace skein::dds;
  try {
    if (opt.dds_file.empty()) opt.dds_file = findDeployFile("dds/loopback.xml");
    loadProfileFile(opt.dds_file, "--dds");
    if (opt.qos_file.empty()) {  // the mission's model, whatever it is
      loadEndpointsOnly();
    } else {
      loadQosFiles(opt.qos_file);
      checkQosProfiles(opt.qos_file);
      delayModelFromQosFile(opt.qos_file);  // the profile's delay model is valid
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skein::agent;
  using namespace skein::dds;
  const bool heap_kept = keepFreedHeapMemory();  // before the first allocation worth keeping
  CLI::App app{"skein-agent: one UAV of a distributed Skein run (Fast DDS). It waits for the ground "
               "station's mission, then flies it."};
  Options opt;
  std::string ground;
  addOptions(app, opt, ground);
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;
  if (!ground.empty()) {
    opt.ground = skein::SenderKey::parse(ground);
    if (!opt.ground) {
      spdlog::error("--ground '{}': not a GUID prefix (12 hex bytes separated by dots, e.g. "
                    "01.0f.a3.5c.00.00.00.00.01.00.00.00)",
                    ground);
      return kExitBadInput;
    }
  }
  spdlog::set_pattern(fmt::format("[%H:%M:%S.%e] [%^%l%$] uav {}: %v", opt.id));
  if (opt.quiet) spdlog::set_level(spdlog::level::warn);
  if (!heap_kept) spdlog::warn("glibc refused the heap settings (mallopt): freed memory goes back to the kernel every step");
  if (opt.security_dir.empty()) spdlog::warn("{}", kUnsecuredNotice);

  Wakeup wakeup;
  SignalWatcher signals(wakeup, false);  // before any other thread
  if (!loadProfiles(opt)) return kExitBadInput;
  try {
    Agent agent(opt, wakeup, signals);
    return agent.run();
  } catch (const DdsError& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitRunFailed;
  }
}
