#pragma once
// skein-bench --e2e's fleet rows (bench_fleet.cpp).
#include <string>

#include <nlohmann/json.hpp>

#include "bench_e2e_options.hpp"

namespace skein::bench {

// Sets bench["fleet"]: per N of fleet_n, the loopback row (with "udp_floor", the plain-UDP
// floor of its fan-out, bench_udp_floor.hpp, and "step_vs_udp_floor") and the namespace row.
void runFleet(const E2eOptions& options, const std::string& arrow, int& domain, nlohmann::json& bench);
std::string formatFleet(const nlohmann::json& bench);  // "" without fleet rows

}  // namespace skein::bench
