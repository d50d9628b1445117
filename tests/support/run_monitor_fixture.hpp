#pragma once
// The fixture of RunMonitor's unit tests: a three-UAV mission (ids 1, 2, 3) of four steps, a
// fake clock (both of the monitor's clocks advance together) and builders of the samples it takes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "skein/monitor/run_monitor.hpp"

namespace skein::test {

using namespace skein::ground;
using Kind = RunDecision::Kind;
using Verdict = RunMonitor::TelemetryVerdict;

inline constexpr std::int64_t kSec = 1'000'000'000;
inline constexpr std::uint64_t kRunId = 7;

inline std::int64_t nsOf(double s) { return std::llround(s * 1e9); }

class RunMonitorTest : public ::testing::Test {
 protected:
  Now t{1000 * kSec, 1'700'000'000 * kSec};
  const Now t0 = t;
  RunMonitor monitor{config(), kRunId, t};

  static MonitorConfig config(bool relayed = false, bool realtime = false) {
    MonitorConfig c;
    c.uav_ids = {1, 2, 3};
    c.steps = 4;
    c.dt_s = 0.5;
    c.realtime = realtime;
    c.relayed = relayed;
    c.timeout_s = 30;
    c.step_timeout_s = 10;
    c.heartbeat_timeout_s = 3;
    return c;
  }
  // Realtime x10 (a step every 0.05 s), 40 steps, a lost UAV awaited 10 s.
  static MonitorConfig realtimeConfig(double heartbeat_timeout_s, double step_timeout_s) {
    MonitorConfig c = config(false, true);
    c.steps = 40;
    c.time_scale = 10;
    c.heartbeat_timeout_s = heartbeat_timeout_s;
    c.step_timeout_s = step_timeout_s;
    c.rejoin_timeout_s = 10;
    return c;
  }
  // A fresh monitor of `c`, started now.
  void restart(const MonitorConfig& c) { monitor = RunMonitor(c, kRunId, t); }
  void advance(double s) {
    t.steady_ns += nsOf(s);
    t.system_ns += nsOf(s);
  }
  RunDecision next() { return monitor.next(t); }

  static StatusSample status(int id, AgentState state, std::uint64_t run = kRunId) {
    StatusSample s;
    s.id = id;
    s.run_id = run;
    s.state = state;
    s.pid = 100 + id;
    s.host = "host";
    return s;
  }
  void statusOfAll(AgentState state) {
    for (int id : {1, 2, 3}) ASSERT_TRUE(monitor.onStatus(status(id, state), t));
  }
  // Every agent ready and every endpoint matched: the steps begin.
  void ready() {
    statusOfAll(AgentState::kReady);
    monitor.setMatching({3, 3, 3});
    ASSERT_EQ(next().kind, Kind::kReady);
  }
  static TelemetrySample telemetry(int id, std::int64_t step, std::uint64_t run = kRunId) {
    TelemetrySample s;
    s.run_id = run;
    s.id = id;
    s.record.id = id;
    s.record.step = step;
    return s;
  }
  void telemetryOf(std::int64_t step, std::vector<int> ids = {1, 2, 3}) {
    for (int id : ids) ASSERT_EQ(monitor.onTelemetry(telemetry(id, step), t), Verdict::kAccepted) << id;
  }
  RunDecision expectTick(std::int64_t k) {
    const RunDecision d = next();
    EXPECT_EQ(d.kind, Kind::kTick);
    EXPECT_EQ(d.step, k);
    return d;
  }
  // From ready to the tick of step `last`, every step's telemetry in.
  void flyTo(std::int64_t last) {
    ready();
    expectTick(0);
    for (std::int64_t k = 1; k <= last; ++k) {
      telemetryOf(k - 1);
      expectTick(k);
    }
  }
  // Answers other than wait until the next wait (or the end).
  std::vector<RunDecision> answers() {
    std::vector<RunDecision> out;
    for (RunDecision d = next(); d.kind != Kind::kWait; d = next()) {
      out.push_back(d);
      if (d.kind == Kind::kDone || d.kind == Kind::kFail) break;
    }
    return out;
  }
  std::string reason() const { return monitor.failure() ? monitor.failure()->reason : std::string(); }
  bool noticed(const std::string& text) {
    bool found = false;
    for (const Notice& n : monitor.takeNotices()) found = found || n.text.find(text) != std::string::npos;
    return found;
  }
};

}  // namespace skein::test
