#pragma once
// The Fast DDS floor of a lockstep step: bench_udp_floor's fan-out with Fast DDS in place of the
// datagrams, and nothing of Skein's. A coordinator writes a StepTick carrying N plans (the size of
// a relayed tick) with the run's transport and QoS profiles (tick_writer, the discovery server);
// N processes read it, spin for the measured solve time in Fast DDS's receive thread (as the
// agents step inline) and write a UavTelemetry carrying a plan (telemetry_writer); the step ends
// with the N-th telemetry of it. Beside the run and the UDP floor it splits the run's step into
// what the middleware costs with these QoS and what Skein adds above it.
#include <string>

#include <nlohmann/json.hpp>

namespace skein::bench {

struct DdsFloorSetup {
  std::string self;        // skein-bench, started as the N echo processes
  std::string dds_file;    // --dds profile (the fleet row's, pointed at its server)
  std::string qos_file;    // --qos file (its endpoints.xml gives tick_* and telemetry_*)
  int domain = 0;
  int plan_length = 20;    // points per plan - 1 (the run's planLength())
  int reference_steps = 5; // the tick's reference window: points - 1 (the run's horizon N)
  int n = 0;               // the fan-out (an echo's telemetry names n - 1 plan ages, as an agent's)
};

// bench.json's "dds_floor" row: {n, spin_us, steps, step_p50_us, step_mean_us, ...}; null when
// the processes could not be started or a step was not answered within 10 s (logged).
nlohmann::json measureDdsFloor(const DdsFloorSetup& s, int n, double spin_us, int steps);

// skein-bench --dds-echo ID (with --dds-echo-of, --dds-echo-plan-length, --dds, --qos, --domain,
// --udp-spin-us): one of the floor's processes; returns its exit code once the coordinator's stop
// tick came (or 30 s of silence).
int runDdsEcho(const DdsFloorSetup& s, int id, double spin_us);

}  // namespace skein::bench
