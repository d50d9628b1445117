#pragma once
// When the agent counts its ground station as lost: its DDS liveliness and its ticks, the
// heartbeats, against the mission's heartbeat timeout and the hold window (--ground-timeout-s).
// Part of AgentSession (session.hpp); pure, time passed in.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>

#include "skein/model/now.hpp"
#include "skein/protocol/notice.hpp"

namespace skein::agent {

class GroundWatch {
 public:
  // Hold window: a silent ground station is lost only after this long (at least the heartbeat
  // timeout); meanwhile one restarted with --resume may take the run up.
  void hold(double s) { hold_s_ = s; }
  double holdS() const { return hold_s_; }
  // The mission is taken (its heartbeat timeout); the ground station was heard `now`.
  void start(double heartbeat_timeout_s, bool realtime, Now now);
  // A tick (every tick is a sign of life). counts: the agent is READY or RUNNING, so the
  // ground station's silence counts from now on (before, it may still be matching).
  void onTick(Now now, bool counts, std::int64_t next_step, Notices& log);
  void onLiveliness(int alive_count, Now now);
  // Time passes: lost, or silent long enough to say so (step: the agent's next step).
  void advance(Now now, std::int64_t next_step, Notices& log);
  bool lost() const { return lost_; }
  const std::string& lostWhy() const { return lost_why_; }
  // How long it is silent mid-run, if long enough (half a heartbeat timeout) for another ground
  // station to take the run over.
  std::optional<double> silentS(Now now) const;

 private:
  double lossS() const { return std::max(heartbeat_timeout_s_, hold_s_); }

  double heartbeat_timeout_s_ = 3;
  bool realtime_ = false;
  double hold_s_ = 0;
  bool alive_seen_ = false;
  std::optional<std::int64_t> unalive_since_ns_;
  bool heartbeats_ = false;  // its ticks count as heartbeats
  std::int64_t heard_ns_ = 0;
  bool lost_ = false;
  std::string lost_why_;
  bool silent_noticed_ = false;  // "holding" logged: its return is logged too
};

}  // namespace skein::agent
