// The distributed system's life: the realtime clock, start order, agents and ground station lost
// mid-run, and the signals that stop them. Log lines only tell a test when a run is under way (the
// "ready" lines), so that it acts mid-run without a fixed sleep.
#include "dds_run_fixture.hpp"

namespace skein::test {

// (c) Realtime: agents on their own clocks, 10x faster than real time (about 20 s).
TEST_F(DdsRun, RealtimePaperArrowAtTimeScale10) {
  ASSERT_EQ(run(ground(16, "out", {"--spawn", "--clock", "realtime", "--time-scale", "10",
                                   "--qos", qos("paper_delay"), "--quiet"}),
                "ground"),
            0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["clock"], "realtime");
  EXPECT_EQ(s["mode"], "dds");
  EXPECT_EQ(s["steps"], 400);
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_EQ(s["obstacle_incursions"], 0);
  EXPECT_EQ(s["bound_violations"], 0);
  for (const auto& u : s["uavs"]) {
    SCOPED_TRACE("UAV " + std::to_string(u["id"].get<int>()));
    ASSERT_TRUE(u["formation_time_s"].is_number()) << u.dump();
    EXPECT_LE(u["formation_time_s"].get<double>(), 110.0);
  }
}

// (d) Agents started before the ground station, and after it: both complete.
TEST_F(DdsRun, AgentsStartedBeforeTheGroundStation) {
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(17, id), log("agent" + std::to_string(id))));
  std::this_thread::sleep_for(1s);  // not a timing assert: the agents are just up first
  ASSERT_EQ(run(ground(17, "out", {"--quiet"}), "ground"), 0);
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  EXPECT_EQ(readJsonFile(dir / "out/summary.json")["steps"], 400);
}

// (direct plans: the agents' plan endpoints match each other while the ground station waits)
TEST_F(DdsRun, GroundStationStartedBeforeTheAgents) {
  Process g(ground(18, "out", {"--quiet", "--plan-exchange", "direct"}), log("ground"));
  std::this_thread::sleep_for(1s);
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(18, id), log("agent" + std::to_string(id))));
  EXPECT_EQ(g.wait(120s), std::optional<int>(0)) << g.output();
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  EXPECT_EQ(readJsonFile(dir / "out/summary.json")["steps"], 400);
  EXPECT_EQ(readJsonFile(dir / "out/run_status.json")["completed"], true);
}

// (e) SIGKILL one spawned agent mid-run: the ground station ends non-zero naming it, and no
// process is left.
TEST_F(DdsRun, SpawnedAgentKilledMidRunIsNamedAndNothingIsLeft) {
  Process g(ground(19, "out", {"--spawn", "--clock", "realtime", "--time-scale", "4"}), log("ground"));
  ASSERT_TRUE(waitForLogs({&g}, "UAVs ready in")) << g.output();
  std::this_thread::sleep_for(2s);  // the run lasts 50 s; this is somewhere in it
  pid_t victim = -1;
  std::vector<pid_t> agents;
  for (pid_t p : skein::test::childrenOf(g.pid())) {
    std::ifstream cmd("/proc/" + std::to_string(p) + "/cmdline");
    std::string args((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    agents.push_back(p);
    if (args.find(std::string("--id\0" "3\0", 7)) != std::string::npos) victim = p;
  }
  ASSERT_EQ(agents.size(), 5u);
  ASSERT_GT(victim, 0);
  ::kill(victim, SIGKILL);
  const auto code = g.wait(60s);
  ASSERT_TRUE(code.has_value()) << g.output();
  EXPECT_NE(*code, 0);
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["lost_ids"], nlohmann::json::array({3})) << status.dump();
  for (pid_t p : agents) EXPECT_TRUE(skein::test::gone(p)) << "agent pid " << p << " left behind";
}

// (e') The same for agents started elsewhere (no --spawn), in lockstep: found by its silence
// (heartbeats). A long scenario (8000 steps) so that the kill lands mid-run.
TEST_F(DdsRun, ExternalAgentKilledMidRunIsFoundByItsSilence) {
  const auto scenario = longArrow();
  std::vector<std::unique_ptr<Process>> agents;
  std::vector<const Process*> logs;
  for (int id = 1; id <= 5; ++id) {
    agents.push_back(std::make_unique<Process>(agent(20, id, {}, false), log("agent" + std::to_string(id))));
    logs.push_back(agents.back().get());
  }
  Process g(ground(20, "out", {"--quiet"}, scenario), log("ground"));
  ASSERT_TRUE(waitForLogs(logs, "(plans relayed by the ground station)")) << g.output() << agentLogs(logs);
  std::this_thread::sleep_for(1s);  // 8000 steps: well inside the run
  ASSERT_TRUE(g.running()) << g.output();
  agents[1]->signal(SIGKILL);  // UAV 2
  const auto code = g.wait(60s);
  ASSERT_TRUE(code.has_value()) << g.output();
  EXPECT_NE(*code, 0);
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["lost_ids"], nlohmann::json::array({2})) << status.dump();
  // The others end by themselves (the stop tick, or the ground station's liveliness).
  for (int i : {0, 2, 3, 4}) {
    const auto c = agents[i]->wait(30s);
    EXPECT_TRUE(c.has_value()) << "UAV " << i + 1 << " did not exit:\n" << agents[i]->output();
  }
}

// The ground station SIGKILLed: its agents notice its silence and exit non-zero by themselves.
TEST_F(DdsRun, AgentsNoticeALostGroundStation) {
  const auto scenario = longArrow();
  std::vector<std::unique_ptr<Process>> agents;
  std::vector<const Process*> logs;
  for (int id = 1; id <= 5; ++id) {
    agents.push_back(std::make_unique<Process>(agent(27, id, {}, false), log("agent" + std::to_string(id))));
    logs.push_back(agents.back().get());
  }
  Process g(ground(27, "out", {"--quiet"}, scenario), log("ground"));
  ASSERT_TRUE(waitForLogs(logs, "(plans relayed by the ground station)")) << g.output() << agentLogs(logs);
  std::this_thread::sleep_for(1s);
  ASSERT_TRUE(g.running()) << g.output();
  g.signal(SIGKILL);
  for (auto& a : agents) {
    const auto c = a->wait(30s);
    ASSERT_TRUE(c.has_value()) << a->output();
    EXPECT_EQ(*c, 4) << a->output();  // kExitAgentGroundLost
  }
}

// SIGINT to the ground station: it stops, its agents are stopped and reaped.
TEST_F(DdsRun, SigintStopsTheGroundStationAndItsAgents) {
  Process g(ground(23, "out", {"--spawn", "--clock", "realtime", "--time-scale", "2"}), log("ground"));
  ASSERT_TRUE(waitForLogs({&g}, "UAVs ready in")) << g.output();
  std::this_thread::sleep_for(1s);
  const auto agents = skein::test::childrenOf(g.pid());
  EXPECT_EQ(agents.size(), 5u);
  g.signal(SIGINT);
  const auto code = g.wait(30s);
  ASSERT_TRUE(code.has_value()) << g.output();
  EXPECT_NE(*code, 0);
  EXPECT_EQ(readJsonFile(dir / "out/run_status.json")["completed"], false);
  for (pid_t p : agents) EXPECT_TRUE(skein::test::gone(p)) << "agent pid " << p << " left behind";
}

TEST_F(DdsRun, AgentExitsCleanlyOnSigterm) {
  Process a(agent(24, 1), log("agent"));
  std::this_thread::sleep_for(1s);
  a.signal(SIGTERM);
  EXPECT_EQ(a.wait(20s), std::optional<int>(0)) << a.output();
}

}  // namespace skein::test
