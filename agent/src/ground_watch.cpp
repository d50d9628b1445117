#include "skein/agent/ground_watch.hpp"

#include <fmt/format.h>

namespace skein::agent {

namespace {
std::int64_t toNs(double s) { return static_cast<std::int64_t>(s * 1e9); }
}  // namespace

void GroundWatch::start(double heartbeat_timeout_s, bool realtime, Now now) {
  heartbeat_timeout_s_ = heartbeat_timeout_s;
  realtime_ = realtime;
  heard_ns_ = now.steady_ns;
}

void GroundWatch::onTick(Now now, bool counts, std::int64_t next_step, Notices& log) {
  if (silent_noticed_) {
    silent_noticed_ = false;
    log.info(fmt::format("the ground station is back after {:.1f} s: continuing at step {}",
                         static_cast<double>(now.steady_ns - heard_ns_) * 1e-9, next_step));
  }
  heard_ns_ = now.steady_ns;
  if (counts) heartbeats_ = true;
}

void GroundWatch::onLiveliness(int alive_count, Now now) {
  if (alive_count > 0) {
    alive_seen_ = true;
    unalive_since_ns_.reset();
  } else if (alive_seen_ && !unalive_since_ns_) {
    unalive_since_ns_ = now.steady_ns;
  }
}

// Once the heartbeats count, only their silence decides: a DDS lease also "ends" when this
// agent itself was paused or starved, and that is not a lost ground station. Before that, lost
// liveliness counts only if not regained within the limit (a loaded start-up can starve the
// ground station's announcements for seconds). A hold window is both limits.
void GroundWatch::advance(Now now, std::int64_t next_step, Notices& log) {
  if (lost_) return;
  const std::int64_t timeout = toNs(lossS());
  if (unalive_since_ns_ && !heartbeats_ && now.steady_ns - *unalive_since_ns_ > timeout) {
    lost_ = true;
    lost_why_ = "its DDS liveliness ended";
  } else if (heartbeats_ && now.steady_ns - heard_ns_ > timeout) {
    lost_ = true;
    lost_why_ = fmt::format("not heard from for {} s", lossS());
  } else if (heartbeats_ && !silent_noticed_ && hold_s_ > heartbeat_timeout_s_ &&
             now.steady_ns - heard_ns_ > toNs(heartbeat_timeout_s_)) {
    silent_noticed_ = true;
    const std::string what = realtime_ ? fmt::format("flying on by the clock from step {}", next_step)
                                       : fmt::format("holding at step {}", next_step);
    log.warn(fmt::format("the ground station is silent for {} s: {} for up to {} s (--ground-timeout-s) for it "
                         "or a ground station resuming the run",
                         heartbeat_timeout_s_, what, hold_s_));
  }
}

std::optional<double> GroundWatch::silentS(Now now) const {
  // Three heartbeats missed (a --resume takes 2 s to speak); not before the heartbeats count: a
  // slow start-up is no silence.
  const std::int64_t silence_ns = toNs(heartbeat_timeout_s_ / 2);
  if (!heartbeats_ || now.steady_ns <= 0 || now.steady_ns - heard_ns_ <= silence_ns) return std::nullopt;
  return static_cast<double>(now.steady_ns - heard_ns_) * 1e-9;
}

}  // namespace skein::agent
