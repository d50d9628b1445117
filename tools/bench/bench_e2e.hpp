#pragma once
// skein-bench --e2e, the distributed part: the 5-agent lockstep DDS run of paper_arrow and the
// scale runs (N agents from skein-scenario), each `skein-ground --spawn --clock lockstep` on a
// DDS domain of its own. Fills bench.json's "dds" and "scale". Timings are noisy: a benchmark,
// never a test.
#include <string>

#include <nlohmann/json.hpp>

#include "bench_e2e_options.hpp"

namespace skein::bench {

// Sets bench["dds"] (the first plan exchange), bench["dds_by_plan_exchange"] (plain),
// bench["dds_secure_by_plan_exchange"] (secure) and bench["scale"] (each row's "security").
void runE2e(const E2eOptions& options, nlohmann::json& bench);

// The rows of the printed table for "dds" and "scale" (empty when they are absent).
std::string formatE2e(const nlohmann::json& bench);

}  // namespace skein::bench
