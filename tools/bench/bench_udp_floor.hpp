#pragma once
// The plain-UDP floor of a lockstep step: what the step of N agents would cost with nothing but
// datagrams on loopback. One coordinator sends a tick (160 B per UAV plus 400 B: smaller than
// today's relayed tick of ~0.4 kB per UAV, which bench_dds_floor carries) to N processes one
// after the other; each spins for the measured solve time and replies 1 kB (a telemetry
// sample); the step ends with the N-th reply. Fast DDS's lockstep step does the same work plus
// everything DDS adds (discovery, reliability, serialisation, threads).
#include <chrono>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/process/process.hpp"

namespace skein::bench {

// bench.json's "udp_floor" row: {n, spin_us, steps, step_p50_us, step_mean_us, ...}. The
// processes are skein-bench itself (`self`) in --udp-echo mode; null when they could not be run.
nlohmann::json measureUdpFloor(const std::string& self, int n, double spin_us, int steps);

// A floor's row from its step times: {n, spin_us, steps, step_p50_us, step_p99_us, step_mean_us}.
nlohmann::json floorRow(int n, double spin_us, int steps, const std::vector<double>& step_us);

// Busy-waits `us` microseconds: a floor process's stand-in for the solve.
void spin(double us);

// Waits for the floor's processes to exit, all within `within` (the rest are killed and reaped by
// their destructors).
void waitAll(std::vector<process::Child>& children, std::chrono::milliseconds within);

// skein-bench --udp-echo PORT --udp-spin-us X: one of the floor's processes (returns its exit code).
int runUdpEcho(int coordinator_port, double spin_us);

}  // namespace skein::bench
