// AgentSession's origin checks (session.hpp, expectGround): which participant may speak for the
// run's control plane, and how far ahead of the step in flight a neighbour's plan may be stamped.
// Without DDS Security these are defence in depth against an outsider that writes well-formed
// samples; they do not stop one that spoofs a GUID prefix (see README "Run integrity").
#include <fmt/format.h>

#include <cmath>

#include "skein/agent/session.hpp"

namespace skein::agent {

void AgentSession::reject(const SenderKey& from, const std::string& topic, const std::string& reason) {
  ++counters_.rejected_samples;
  if (!rejected_.add(from, topic, reason)) return;
  notice(Notice::Level::kWarn, fmt::format("dropped a sample from participant {} ({}): {} (further ones from this "
                                           "writer are counted, not logged)",
                                           from.text(), topic, reason));
}

bool AgentSession::fromGround(const SenderKey& from, const std::string& topic, Now now) {
  if (!from.known() || !ground_.known() || from == ground_) return true;
  // A ground station that fell silent mid-run (three heartbeats missed; a --resume takes 2 s to
  // speak) is gone: the next one to speak for the run takes it up. Not before the run's
  // heartbeats count: a slow start-up is no silence.
  const std::int64_t silence_ns = timeoutNs(mission_.heartbeat_timeout_s / 2);
  if (ground_heartbeats_ && now.steady_ns > 0 && now.steady_ns - ground_heard_ns_ > silence_ns) {
    notice(Notice::Level::kInfo,
           fmt::format("the run's control plane now comes from participant {} (participant {} was silent for "
                       "{:.1f} s)",
                       from.text(), ground_.text(), static_cast<double>(now.steady_ns - ground_heard_ns_) * 1e-9));
    ground_ = from;
    return true;
  }
  reject(from, topic, fmt::format("the run's ground station is participant {}", ground_.text()));
  return false;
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
