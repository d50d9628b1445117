// Rejoin instead of dying: an agent SIGKILLed mid-run and restarted with the same command line
// takes its UAV up again from the ground station's held state, and the run completes with the
// outage in summary.json and run_status.json; not restarted, the run fails naming it after
// --rejoin-timeout-s. Agents are started by hand (with the run's --run-id), as a user restarts
// one. The protocol itself: test_run_monitor_rejoin.cpp, test_agent_rejoin.cpp.
#include "dds_run_fixture.hpp"

namespace skein::test {

namespace {

// Polls `path` until `pred` holds on its JSON (a run's files are replaced atomically). False
// after `limit`.
template <typename Pred>
bool waitForJson(const fs::path& path, Pred pred, std::chrono::seconds limit = 60s) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    const nlohmann::json j = readJsonFile(path);
    if (!j.is_null() && pred(j)) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

// Rows of UAV `id` in a log.
std::size_t rowsOf(const Log& log, int id) {
  std::size_t n = 0;
  for (const auto& [key, row] : log) n += key.second == id;
  return n;
}

}  // namespace

class DdsRejoin : public DdsRun {
 protected:
  std::vector<std::string> agentArgs(int domain, int id, const std::string& run_id) {
    return agent(domain, id, {"--run-id", run_id}, false);
  }
  // Five agents by hand; returns them (UAV id - 1 indexes them).
  std::vector<std::unique_ptr<Process>> startAgents(int domain, const std::string& run_id) {
    std::vector<std::unique_ptr<Process>> agents;
    for (int id = 1; id <= 5; ++id)
      agents.push_back(std::make_unique<Process>(agentArgs(domain, id, run_id), log("agent" + std::to_string(id))));
    return agents;
  }
  // SIGKILLs UAV id's agent and starts it again with the same arguments.
  std::unique_ptr<Process> killAndRestart(std::vector<std::unique_ptr<Process>>& agents, int domain, int id,
                                          const std::string& run_id) {
    agents[static_cast<std::size_t>(id - 1)]->signal(SIGKILL);
    EXPECT_TRUE(agents[static_cast<std::size_t>(id - 1)]->wait(10s).has_value());
    return std::make_unique<Process>(agentArgs(domain, id, run_id), log("agent" + std::to_string(id) + "_again"));
  }
  // Lockstep, 8000 steps (the kill lands mid-run), run id DOMAIN01: UAV 3's agent killed and
  // restarted; the ground station and the restarted agent exit 0, one outage recorded.
  void flyLockstepWithRejoin(int domain, std::vector<std::string> ground_extra) {
    const std::string run_id = std::to_string(domain) + "01";
    const auto scenario = longArrow();
    auto agents = startAgents(domain, run_id);
    ground_extra.insert(ground_extra.begin(), {"--run-id", run_id});
    Process g(ground(domain, "out", ground_extra, scenario), log("ground"));
    ASSERT_TRUE(underWay("out")) << g.output();
    const auto again = killAndRestart(agents, domain, 3, run_id);
    ASSERT_EQ(g.wait(150s), std::optional<int>(0)) << g.output() << "\n--- restarted agent:\n" << again->output();
    EXPECT_EQ(again->wait(30s), std::optional<int>(0)) << again->output();
    const auto status = readJsonFile(dir / "out/run_status.json");
    EXPECT_EQ(status["completed"], true) << status.dump();
    ASSERT_EQ(status["outages"].size(), 1u) << status.dump();
  }
  // The run is under way: its status file says so, with some steps in log.csv.
  bool underWay(const std::string& out, std::int64_t steps = 20) {
    return waitForJson(dir / out / "run_status.json", [&](const nlohmann::json& j) {
      return j.value("state", "") == "running" && j.value("steps_complete", std::int64_t{0}) >= steps;
    });
  }
};

// Lockstep: UAV 3's agent killed mid-run and started again with the same arguments: the barrier
// waits for it, it resumes where it was, the run completes with every step of every UAV.
TEST_F(DdsRejoin, LockstepAgentKilledAndRestartedTakesItsUavUpAgain) {
  ASSERT_NO_FATAL_FAILURE(flyLockstepWithRejoin(61, {}));
  const auto status = readJsonFile(dir / "out/run_status.json");
  const auto summary = readJsonFile(dir / "out/summary.json");
  ASSERT_EQ(summary["outages"].size(), 1u) << summary.dump();
  const nlohmann::json& o = summary["outages"][0];
  EXPECT_EQ(o["id"], 3);
  EXPECT_GT(o["lost_at_step"].get<std::int64_t>(), 0);
  EXPECT_EQ(o["rejoined_at_step"], o["lost_at_step"]);  // the barrier waited: no step without it
  EXPECT_EQ(o["steps_missing"], 0);
  EXPECT_EQ(summary["collisions"], 0);
  EXPECT_EQ(summary["obstacle_incursions"], 0);
  const Log out = readLog(dir / "out/log.csv");
  EXPECT_EQ(out.size(), 5u * 8000u);
  for (int id = 1; id <= 5; ++id) EXPECT_EQ(rowsOf(out, id), 8000u) << "UAV " << id;
  EXPECT_TRUE(status["refused_claims"].empty()) << status.dump();  // the restart is no impostor
}

// Lockstep with direct plans: the neighbours take the restarted agent's plans (the ground
// station's held state released UAV 3's id; mission time stood still, so its old plans never
// looked stale). At most one step flies without UAV 3's plan: the killed agent's last one, if it
// died after its telemetry (written first) and before its plan left; before, the 5 steps after
// the rejoin did (until its plans were a heartbeat timeout of mission time newer).
TEST_F(DdsRejoin, LockstepDirectPlansNeighboursTakeTheRestartedAgentsPlans) {
  ASSERT_NO_FATAL_FAILURE(flyLockstepWithRejoin(84, {"--plan-exchange", "direct"}));
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_EQ(status["outages"][0]["rejoined_at_step"], status["outages"][0]["lost_at_step"]) << status.dump();
  for (const char* id : {"1", "2", "4", "5"})
    EXPECT_LE(status["agents"][id]["missing_plans"].get<int>(), 1) << "UAV " << id << " flew without UAV 3's plan\n"
                                                                   << status.dump();
  const auto summary = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(summary["collisions"], 0);
  const Log out = readLog(dir / "out/log.csv");
  for (int id = 1; id <= 5; ++id) EXPECT_EQ(rowsOf(out, id), 8000u) << "UAV " << id;
}

// Not restarted: the run fails after --rejoin-timeout-s naming the UAV.
TEST_F(DdsRejoin, LockstepAgentKilledAndNotRestartedFailsTheRunNamingIt) {
  const auto scenario = longArrow();
  auto agents = startAgents(62, "6201");
  Process g(ground(62, "out", {"--run-id", "6201", "--rejoin-timeout-s", "2"}, scenario), log("ground"));
  ASSERT_TRUE(underWay("out")) << g.output();
  agents[2]->signal(SIGKILL);
  const auto code = g.wait(60s);
  ASSERT_TRUE(code.has_value()) << g.output();
  EXPECT_EQ(*code, 1) << g.output();
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["lost_ids"], nlohmann::json::array({3})) << status.dump();
  const std::string reason = status["reason"];
  EXPECT_NE(reason.find("UAV 3 did not rejoin within 2 s"), std::string::npos) << reason;
  ASSERT_EQ(status["outages"].size(), 1u);
  EXPECT_TRUE(status["outages"][0]["rejoined_at_step"].is_null());
  for (int i : {0, 1, 3, 4}) EXPECT_TRUE(agents[i]->wait(30s).has_value()) << agents[i]->output();
}

// Realtime (x8): the others fly on while UAV 3 is away; the restarted agent takes it up at the
// step then due; the steps it missed have no row, and the outage says how many.
TEST_F(DdsRejoin, RealtimeAgentKilledAndRestartedTakesItsUavUpAgain) {
  auto agents = startAgents(63, "6301");
  Process g(ground(63, "out", {"--run-id", "6301", "--clock", "realtime", "--time-scale", "8"}), log("ground"));
  ASSERT_TRUE(underWay("out", 60)) << g.output();
  const auto again_p = killAndRestart(agents, 63, 3, "6301");
  Process& again = *again_p;
  ASSERT_EQ(g.wait(150s), std::optional<int>(0)) << g.output() << "\n--- restarted agent:\n" << again.output();
  again.wait(30s);
  const auto summary = readJsonFile(dir / "out/summary.json");
  ASSERT_EQ(summary["outages"].size(), 1u) << summary.dump();
  const nlohmann::json& o = summary["outages"][0];
  EXPECT_EQ(o["id"], 3);
  const std::int64_t missing = o["steps_missing"];
  EXPECT_GT(missing, 0);
  EXPECT_EQ(o["rejoined_at_step"].get<std::int64_t>() - o["lost_at_step"].get<std::int64_t>(), missing);
  EXPECT_EQ(summary["collisions"], 0);
  const Log out = readLog(dir / "out/log.csv");
  EXPECT_EQ(rowsOf(out, 3), 400u - static_cast<std::size_t>(missing));
  for (int id : {1, 2, 4, 5}) EXPECT_EQ(rowsOf(out, id), 400u) << "UAV " << id;
  EXPECT_EQ(readJsonFile(dir / "out/run_status.json")["outages"].size(), 1u);
}

}  // namespace skein::test
