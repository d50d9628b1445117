#pragma once
// The received-sample fuzzer's input: one byte naming the message type, then the sample as it
// arrives from the wire (CDR with its encapsulation header), deserialized by the same type
// support the programs register. The checks are run with the context of paper_arrow, the run
// the seed corpus (sample_corpus.cpp) comes from.
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "skein/scenario/scenario.hpp"

namespace skein::fuzz {

enum class SampleType : std::uint8_t {
  kMission, kReference, kObstacles, kPlan, kTick, kTelemetry, kStatus, kCount
};
inline const char* sampleTypeName(SampleType t) {
  static const char* const names[] = {"mission", "reference", "obstacles", "plan", "tick", "telemetry", "status"};
  return names[static_cast<int>(t)];
}

struct SampleContext {
  Scenario scenario;
  int horizon = 0;         // N: reference windows hold N + 1 points
  int plan_length = 0;      // plans hold plan_length + 1 positions
  std::int64_t steps = 0;  // telemetry steps are in [0, steps)
};

inline SampleContext paperContext() {
  SampleContext c;
  c.scenario = loadScenario((sourceDir() / "deploy" / "scenarios" / "paper_arrow.yaml").string());
  c.horizon = c.scenario.controller.horizon;
  c.plan_length = c.scenario.controller.planLength();
  c.steps = c.scenario.steps();
  return c;
}

}  // namespace skein::fuzz
