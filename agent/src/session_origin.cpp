// AgentSession's origin checks (session.hpp, expectGround): what the session knows of time for
// the identity rules (AgentOrigins): the ground station's silence, and how far ahead of the step
// in flight a neighbour's plan may be stamped. Defence in depth without DDS Security; a spoofed
// GUID prefix is not stopped (docs/security.md, run integrity).
#include <fmt/format.h>

#include <cmath>

#include "skein/agent/session.hpp"

namespace skein::agent {

bool AgentSession::fromGround(const SenderKey& from, const std::string& topic, Now now) {
  return origins_.fromGround(from, topic, ground_watch_.silentS(now), notices_);
}

bool AgentSession::stampInBounds(const NeighbourPlan& plan, const SenderKey& from, Now now) {
  std::int64_t limit = std::max(next_step_, newest_tick_);
  if (resume_from_) limit = std::max(limit, *resume_from_ + 1);
  if (mission_.realtime) {
    // A neighbour runs step k at its system time t_k, never before: a plan stamped past the step
    // due now (one step of slack for the hosts' clocks) is not anybody's yet.
    if (now.system_ns == 0) return true;
    const double period_s = mission_.dt_s / mission_.time_scale;
    limit = mission_.start_time_ns == 0
                ? 0
                : static_cast<std::int64_t>(std::floor(static_cast<double>(now.system_ns - mission_.start_time_ns) *
                                                       1e-9 / period_s)) + 1;
  }
  if (plan.step <= limit) return true;
  reject(from, fmt::format("plan of UAV {}", plan.id),
         fmt::format("stamped step {}, ahead of the step in flight ({})", plan.step, limit));
  return false;
}

}  // namespace skein::agent
