#pragma once
// The fixture of AgentSession's unit tests: UAV 1 of a three-UAV mission of four steps, a fake
// clock (both of the session's clocks advance together) and builders of the samples it takes.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "skein/agent/session.hpp"
#include "sender_keys.hpp"

namespace skein::test {

using namespace skein::agent;
using Kind = Decision::Kind;

inline constexpr std::int64_t kSecond = 1'000'000'000;
inline constexpr std::uint64_t kRun = 7;

inline std::int64_t ns(double s) { return static_cast<std::int64_t>(s * 1e9); }

class AgentSessionTest : public ::testing::Test {
 protected:
  AgentSession session{1};
  Now t{1000 * kSecond, 1'700'000'000 * kSecond};

  void advance(double s) {
    t.steady_ns += ns(s);
    t.system_ns += ns(s);
  }
  Decision next() { return session.next(t); }

  static SessionConfig mission(bool relayed = false, bool realtime = false) {
    SessionConfig c;
    c.run_id = kRun;
    c.mission_id = "arrow";
    c.uav_ids = {1, 2, 3};
    c.steps = 4;
    c.dt_s = 0.5;
    c.realtime = realtime;
    c.relayed = relayed;
    c.plan_timeout_s = 2;
    c.heartbeat_timeout_s = 3;
    c.obstacle_revision = 1;
    return c;
  }
  static Matching allMatched(int peers = 2) { return {peers, peers, 1, 1, 1}; }
  static std::vector<ReferencePoint> window() { return std::vector<ReferencePoint>(6); }
  static TickSample tick(std::int64_t k, std::uint32_t revision = 1, bool with_reference = true) {
    TickSample s;
    s.run_id = kRun;
    s.step = k;
    s.obstacle_revision = revision;
    s.has_reference = with_reference;
    if (with_reference) s.reference = window();
    return s;
  }
  static TickSample stopTick(const std::string& reason) {
    TickSample s = tick(-1, 1, false);
    s.stop = true;
    s.stop_reason = reason;
    return s;
  }
  static NeighbourPlan plan(int id, std::int64_t step) {
    NeighbourPlan p;
    p.id = id;
    p.step = step;
    return p;
  }
  // Mission, map and endpoints (and with direct plans the other UAVs' statuses, from
  // participants key(2), key(3)): READY.
  void ready(SessionConfig c = mission()) {
    ASSERT_TRUE(session.onMission(c, t));
    ASSERT_EQ(next().kind, Kind::kStartMission);
    session.onObstacleMap(kRun, 1, {}, "");
    if (!c.relayed) bindPeers(c);
    session.setMatching(allMatched(c.relayed ? 0 : 2));
    ASSERT_EQ(next().kind, Kind::kReady);
  }
  void bindPeers(const SessionConfig& c) {
    for (int id : c.uav_ids) {
      if (id == 1) continue;  // the fixture's own UAV
      Claim status;
      status.from = key(static_cast<std::uint8_t>(id));
      status.run_id = c.run_id;
      status.state = AgentState::kReady;
      session.onPeerStatus(id, status);
    }
  }
  // A 100-step mission READY, the run's ticks out to step k: no plan stamped up to k is ahead of
  // the step in flight (plans stamped later are refused).
  void readyWithTicksTo(std::int64_t k) {
    SessionConfig c = mission();
    c.steps = 100;
    ready(c);
    ASSERT_TRUE(session.onTick(tick(k), t));
  }
  void plansOf(std::int64_t step) {
    for (int id : {2, 3}) ASSERT_EQ(session.onPlan(kRun, id, plan(id, step), ""), AgentSession::PlanVerdict::kAccepted);
  }
  // Runs the step next() asks for; returns its inputs' plan count.
  std::size_t runStep(std::int64_t k) {
    const Decision d = next();
    EXPECT_EQ(d.kind, Kind::kStep);
    EXPECT_EQ(d.step, k);
    const StepInputs in = session.beginStep(k, t);
    session.endStep(k);
    return in.plans.size();
  }
  // Every step of the mission, each with its tick and the plans of the step before.
  void flyAllSteps() {
    for (std::int64_t k = 0; k < session.mission().steps; ++k) {
      ASSERT_TRUE(session.onTick(tick(k), t));
      if (k > 0) plansOf(k - 1);
      runStep(k);
    }
    ASSERT_TRUE(session.allStepsRun());
  }
  static void expectFailedStatus(AgentSession& s, Now now, const std::string& reason) {
    const auto status = s.takeStatus(now);
    ASSERT_TRUE(status);
    EXPECT_EQ(status->state, AgentState::kFailed);
    EXPECT_EQ(status->reason, reason);
  }
  bool noticed(const std::string& text) {
    bool found = false;
    for (const Notice& n : session.takeNotices()) found = found || n.text.find(text) != std::string::npos;
    return found;
  }
};

}  // namespace skein::test
