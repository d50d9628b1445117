#pragma once
// The time the protocol cores (AgentSession, RunMonitor) are given, read once by their adapters:
// steady for timeouts, system for the realtime schedule (every host's step k is at the same
// system time). The cores never read a clock themselves, so a fake one can drive them.
#include <cstdint>

namespace skein {

struct Now {
  std::int64_t steady_ns = 0;
  std::int64_t system_ns = 0;
};

}  // namespace skein
