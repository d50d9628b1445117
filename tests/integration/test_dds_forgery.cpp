// An outsider on the run's domain (skein_forger) with DDS Security off, writing well-formed
// samples with the run's id: a forged obstacle map, stop and tick, telemetry of UAV 1 (racing
// its agent; realtime: bursts of future steps), a phantom plan in another UAV's name, a forged
// mission before the agents start. Each is dropped and counted (run_status.json: the agents'
// rejected_samples, the ground station's rejected_writers), and the run is the clean one: bit for
// bit skein-sim's in lockstep. Domains 78 .. 83.
#include "dds_run_fixture.hpp"

namespace skein::test {

class DdsForgery : public DdsRun {
 protected:
  void SetUp() override {
    DdsRun::SetUp();
    ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--out", (dir / "sim").string(),
                   "--quiet", "--no-plots"},
                  "sim"),
              0);
    sim = readLog(dir / "sim/log.csv");
    ASSERT_EQ(sim.size(), 2000u);
  }
  std::vector<std::string> forger(int domain, const std::string& forgery, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {SKEIN_FORGER_BIN, "--domain", std::to_string(domain), "--dds",
                                  source("deploy/dds/loopback.xml"), "--qos", qos("ideal"), "--forge", forgery};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  // The forger's participant as the agents report it: listed per writer, with who saw it.
  static bool agentsNamed(const nlohmann::json& status, const std::string& topic_part) {
    for (const auto& w : status.value("rejected_writers", nlohmann::json::array()))
      if (w.value("seen_by", nlohmann::json()).is_number() && w["count"].get<long>() > 0 &&
          w["topic"].get<std::string>().find(topic_part) != std::string::npos)
        return true;
    return false;
  }
  static long agentsRejected(const nlohmann::json& status) {
    long n = 0;
    for (const auto& [id, a] : status["agents"].items()) n += a.value("rejected_samples", 0L);
    return n;
  }
  // The ground station's count of one writer's rejected samples on `topic`.
  static long groundRejected(const nlohmann::json& status, const std::string& topic) {
    long n = 0;
    for (const auto& w : status.value("rejected_writers", nlohmann::json::array()))
      if (w["topic"] == topic) n += w["count"].get<long>();
    return n;
  }
  // A lockstep run of paper_arrow with `forgers` at work: completed, bitwise the simulator's.
  nlohmann::json cleanRunDespite(int domain, std::vector<Process*> forgers, std::vector<std::string> extra = {}) {
    extra.insert(extra.begin(), {"--spawn", "--quiet"});
    const int code = run(ground(domain, "out", extra), "ground");
    for (Process* f : forgers) {
      f->signal(SIGTERM);
      EXPECT_TRUE(f->wait(30s).has_value()) << f->output();
    }
    EXPECT_EQ(code, 0) << output("ground");
    EXPECT_EQ(bitwiseDifferences(sim, readLog(dir / "out/log.csv")), 0) << "the forgery changed the run";
    const auto status = readJsonFile(dir / "out/run_status.json");
    expectExact(status);
    return status;
  }
  Log sim;
};

// A newer obstacle map without obstacles: every agent took it (UAV 4 flew through O1).
TEST_F(DdsForgery, AForgedObstacleMapIsDroppedAndCounted) {
  Process f(forger(78, "obstacles"), log("forger"));
  const auto status = cleanRunDespite(78, {&f});
  EXPECT_GT(agentsRejected(status), 0) << status.dump();
  EXPECT_TRUE(agentsNamed(status, "obstacle")) << status.dump();
}

// A stop tick blaming UAV 1 (every agent aborted) and ticks of the next step before their time.
TEST_F(DdsForgery, AForgedStopAndEarlyTicksAreDroppedAndCounted) {
  Process f(forger(79, "stop"), log("forger"));
  const auto status = cleanRunDespite(79, {&f});
  EXPECT_GT(agentsRejected(status), 0) << status.dump();
  EXPECT_TRUE(agentsNamed(status, "tick")) << status.dump();
}

// Telemetry of UAV 1 at the step in flight, racing its agent: the ground station logs only the
// agent's (the UAV id is bound to it; before step 0 every step is ahead of the lockstep step).
TEST_F(DdsForgery, ForgedTelemetryRacingTheAgentNeverReachesTheLog) {
  Process f(forger(83, "telemetry"), log("forger"));
  const auto status = cleanRunDespite(83, {&f});
  long refused = groundRejected(status, "telemetry of UAV 1");
  for (const auto& c : status["refused_claims"]) refused += c["samples_dropped"].get<long>();
  EXPECT_GT(refused, 0) << status.dump();
}

// Phantom plans in UAV 2's name across UAV 1's path, at the step in flight and stamped up to 20
// steps ahead (agents stopped waiting for the real plans): refused at every agent.
TEST_F(DdsForgery, PhantomPlansInAnotherUavsNameAreDroppedAndCounted) {
  Process now(forger(81, "plan", {"--as", "2"}), log("forger_now"));
  Process ahead(forger(81, "plan", {"--as", "2", "--future"}), log("forger_ahead"));
  const auto status = cleanRunDespite(81, {&now, &ahead}, {"--plan-exchange", "direct"});
  EXPECT_GT(agentsRejected(status), 0) << status.dump();
}

// Realtime: telemetry of UAV 1 for future steps, 16 at once, round every future step (all at once
// replaced every real row).
TEST_F(DdsForgery, RealtimeTelemetryOfFutureStepsIsDroppedAndCounted) {
  Process f(forger(80, "telemetry", {"--future"}), log("forger"));
  const int code = run(ground(80, "out", {"--spawn", "--quiet", "--clock", "realtime", "--time-scale", "20"}), "ground");
  f.signal(SIGTERM);
  EXPECT_TRUE(f.wait(30s).has_value()) << f.output();
  ASSERT_EQ(code, 0) << output("ground");
  const Log rows = readLog(dir / "out/log.csv");
  ASSERT_EQ(rows.size(), 2000u);
  // The forger's rows: UAV 1's start moved 5 km east, at every step.
  const double forged_x = std::stod(cell(sim.at({0, 1}), LogColumn::kX)) + 5000;
  const double forged_y = std::stod(cell(sim.at({0, 1}), LogColumn::kY));
  int forged_rows = 0;
  for (const auto& [key, row] : rows)
    forged_rows += key.second == 1 && std::stod(cell(row, LogColumn::kX)) == forged_x &&
                   std::stod(cell(row, LogColumn::kY)) == forged_y;
  EXPECT_EQ(forged_rows, 0);
  // Realtime flies close to the simulator's run (plans may come a step late), never 5 km off.
  EXPECT_LT(maxPositionDifference(sim, rows), 1000);
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_GT(groundRejected(status, "telemetry of UAV 1"), 0) << status.dump();
}

// A copy of the run's mission (its id, half its steps) published before the agents start: they
// are told the ground station (--ground, as --spawn does) and refuse it; the ground station does
// not give way to it either (it was written after its own).
TEST_F(DdsForgery, AForgedMissionPublishedBeforeTheAgentsStartIsRefused) {
  Process g(ground(82, "out", {"--quiet"}), log("ground"));
  std::string participant;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (participant.empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);
    if (!fs::exists(dir / "out/run_status.json")) continue;
    try {
      participant = readJsonFile(dir / "out/run_status.json").value("ground_participant", "");
    } catch (const std::exception&) {  // being replaced: read it again
    }
  }
  ASSERT_FALSE(participant.empty()) << g.output();
  const fs::path ready = dir / "forged";
  Process f(forger(82, "mission", {"--ready-file", ready.string()}), log("forger"));
  while (!fs::exists(ready) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(fs::exists(ready)) << f.output();
  std::this_thread::sleep_for(500ms);  // its durable sample is out: an agent starting now finds both
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(82, id, {"--ground", participant}), log("agent" + std::to_string(id))));
  const auto code = g.wait(150s);
  f.signal(SIGTERM);
  EXPECT_TRUE(f.wait(30s).has_value()) << f.output();
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  ASSERT_EQ(code, std::optional<int>(0)) << g.output();
  EXPECT_EQ(bitwiseDifferences(sim, readLog(dir / "out/log.csv")), 0);
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_GT(groundRejected(status, "mission"), 0) << status.dump();
  // Each agent that met it refused it. Not every agent need meet it: the run's 400 steps can
  // end in half a second, before a late agent's reader has been matched with the forger's
  // durable writer (a fresh-clone CI run: 4 of 5). An agent that had taken the forged mission
  // would have flown half the steps, which the bitwise comparison above rules out.
  EXPECT_GE(agentsRejected(status), 1) << status.dump();
}

}  // namespace skein::test
