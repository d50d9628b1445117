// Runs that cannot be confused: two runs on one domain, a second agent claiming a UAV id that
// flies, a second ground station for a run. Each run's endpoints live in its own DDS partition;
// a UAV id is bound to the participant that first speaks for it (test_identity_*.cpp: the rules).
#include <cmath>

#include "dds_run_fixture.hpp"

namespace skein::test {

namespace {

// Largest distance between consecutive rows of UAV `id` (a row of someone else's UAV 3 shows as a
// jump: it flies from its own initial state).
double largestJump(const Log& log, int id) {
  double worst = 0;
  const Row* prev = nullptr;
  for (const auto& [key, row] : log) {
    if (key.second != id) continue;
    if (prev) {
      const double dx = std::stod(cell(row, LogColumn::kX)) - std::stod(cell(*prev, LogColumn::kX));
      const double dy = std::stod(cell(row, LogColumn::kY)) - std::stod(cell(*prev, LogColumn::kY));
      worst = std::max(worst, std::hypot(dx, dy));
    }
    prev = &row;
  }
  return worst;
}

const nlohmann::json* refusedClaimOf(const nlohmann::json& status, int id) {
  for (const auto& c : status["refused_claims"])
    if (c["uav_id"] == id) return &c;
  return nullptr;
}

}  // namespace

// Two `skein-ground --spawn` on one domain at once (one plans relayed, one direct): each flies
// its own five agents, bit for bit skein-sim's run.
TEST_F(DdsRun, TwoSpawnedRunsOnOneDomainBothFlyTheirOwnAgents) {
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--out", (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  Process a(ground(45, "a", {"--spawn", "--quiet"}), log("ground_a"));
  Process b(ground(45, "b", {"--spawn", "--quiet", "--plan-exchange", "direct"}), log("ground_b"));
  EXPECT_EQ(a.wait(150s), std::optional<int>(0)) << a.output();
  EXPECT_EQ(b.wait(150s), std::optional<int>(0)) << b.output();
  const Log sim = readLog(dir / "sim/log.csv");
  ASSERT_EQ(sim.size(), 2000u);
  for (const char* out : {"a", "b"}) {
    SCOPED_TRACE(out);
    const auto status = readJsonFile(dir / out / "run_status.json");
    EXPECT_EQ(status["completed"], true) << status.dump();
    expectExact(status);
    EXPECT_TRUE(status["refused_claims"].empty()) << status.dump();
    EXPECT_EQ(bitwiseDifferences(sim, readLog(dir / out / "log.csv")), 0);
  }
  EXPECT_NE(readJsonFile(dir / "a/run_status.json")["run_id"], readJsonFile(dir / "b/run_status.json")["run_id"]);
}

// A second `skein-agent --id 3` while UAV 3 flies (lockstep, direct plans): it gives the id up and
// exits 6 naming the one flying it; the ground station names it in run_status.json; nothing of
// it reaches the run, which is still skein-sim's bit for bit.
TEST_F(DdsRun, ASecondAgentClaimingAFlyingIdIsRefusedAndNamed) {
  const auto scenario = longArrow("1000");
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--out", (dir / "sim").string(), "--quiet",
                 "--no-plots"},
                "sim"),
            0);
  Process g(ground(46, "out", {"--spawn", "--plan-exchange", "direct"}, scenario), log("ground"));
  ASSERT_TRUE(waitForLogs({&g}, "UAVs ready in")) << g.output();
  Process impostor(agent(46, 3, {}, false), log("impostor"));
  const auto code = impostor.wait(60s);
  ASSERT_TRUE(code.has_value()) << impostor.output();
  EXPECT_EQ(*code, 6) << impostor.output();  // kExitIdentityTaken
  EXPECT_NE(impostor.output().find("UAV id 3 is already flown"), std::string::npos) << impostor.output();
  EXPECT_TRUE(g.running()) << "the run ended before the impostor was refused: make it longer\n" << g.output();
  EXPECT_EQ(g.wait(150s), std::optional<int>(0)) << g.output();
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_EQ(status["completed"], true) << status.dump();
  expectExact(status);
  const nlohmann::json* claim = refusedClaimOf(status, 3);
  ASSERT_NE(claim, nullptr) << status.dump();
  EXPECT_EQ((*claim)["pid"], impostor.pid()) << status.dump();
  const Log sim = readLog(dir / "sim/log.csv");
  EXPECT_EQ(bitwiseDifferences(sim, readLog(dir / "out/log.csv")), 0);
}

// The same in realtime: no row of the impostor's telemetry in log.csv (UAV 3's track has no jump), and it is named.
TEST_F(DdsRun, ASecondAgentInARealtimeRunLeavesNoRowsAndIsNamed) {
  Process g(ground(47, "out", {"--spawn", "--clock", "realtime", "--time-scale", "8"}), log("ground"));
  ASSERT_TRUE(waitForLogs({&g}, "UAVs ready in")) << g.output();
  std::this_thread::sleep_for(1s);  // 25 s of run: UAV 3 is far from its initial position
  Process impostor(agent(47, 3, {}, false), log("impostor"));
  EXPECT_EQ(g.wait(150s), std::optional<int>(0)) << g.output();
  impostor.wait(30s);  // exits by itself (given up, or at the stop); killed otherwise
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_EQ(status["completed"], true) << status.dump();
  const nlohmann::json* claim = refusedClaimOf(status, 3);
  ASSERT_NE(claim, nullptr) << status.dump() << impostor.output();
  EXPECT_EQ((*claim)["pid"], impostor.pid());
  const Log out = readLog(dir / "out/log.csv");
  EXPECT_EQ(out.size(), 2000u);
  // A UAV flies at most speed_max_mps (200) * dt_s (0.5) = 100 m a step.
  EXPECT_LE(largestJump(out, 3), 100.0);
}

// A second ground station for a run already flying (--run-id): refused (exit 6) naming the
// other one's mission (its pid); it sends nothing into the run, which completes.
TEST_F(DdsRun, ASecondGroundStationForTheSameRunIsRefusedAndNamed) {
  const auto scenario = longArrow("1000");
  Process first(ground(48, "first", {"--spawn", "--run-id", "4242"}, scenario), log("first"));
  ASSERT_TRUE(waitForLogs({&first}, "UAVs ready in")) << first.output();
  ASSERT_TRUE(first.running()) << first.output();
  const int code = run(ground(48, "second", {"--spawn", "--run-id", "4242"}, scenario), "second");
  EXPECT_EQ(code, 6);
  const auto refused = readJsonFile(dir / "second/run_status.json");
  EXPECT_EQ(refused["completed"], false);
  const std::string reason = refused["reason"];
  EXPECT_NE(reason.find("run 4242 already has a ground station"), std::string::npos) << reason;
  EXPECT_NE(reason.find("-" + std::to_string(first.pid())), std::string::npos) << reason;  // its mission id
  EXPECT_EQ(first.wait(150s), std::optional<int>(0)) << first.output();
  const auto status = readJsonFile(dir / "first/run_status.json");
  EXPECT_EQ(status["completed"], true) << status.dump();
  EXPECT_EQ(status["run_id"], "4242");
  expectExact(status);
}

// Agents started by hand with --run-id join that run only: a ground station of another run on
// the domain does not get them (it times out), the one they were started for completes.
TEST_F(DdsRun, AgentsStartedForARunIgnoreAnotherRunsMission) {
  Process decoy(ground(49, "decoy", {"--quiet", "--timeout-s", "8"}), log("decoy"));
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(49, id, {"--run-id", "77"}), log("agent" + std::to_string(id))));
  EXPECT_NE(decoy.wait(60s), std::optional<int>(0)) << decoy.output();
  const auto decoy_status = readJsonFile(dir / "decoy/run_status.json");
  EXPECT_EQ(decoy_status["completed"], false);
  EXPECT_EQ(decoy_status["missing_ids"].size(), 5u) << decoy_status.dump();
  ASSERT_EQ(run(ground(49, "run", {"--quiet", "--run-id", "77"}), "run"), 0);
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  EXPECT_EQ(readJsonFile(dir / "run/summary.json")["steps"], 400);
}

// Who is told of an agent's status: an outsider's status writer (UAV 99's partition) is matched
// by the ground station alone in a relayed run, by every agent too with direct plans (whose plans
// count for which id). An agent watches other claims of its own id on that id's claim topic, not
// here: a discovery server relates participants by topic, so agents reading skein_status were each
// told of every other agent and kept liveliness with all of them (100 agents never started).
TEST_F(DdsRun, OnlyTheGroundStationReadsTheAgentsStatusWithRelayedPlans) {
  for (const std::string exchange : {"relayed", "direct"}) {
    const std::string out = "out_" + exchange;
    Process forger({SKEIN_FORGER_BIN, "--domain", "115", "--dds", source("deploy/dds/loopback.xml"), "--qos",
                    qos("ideal"), "--forge", "status"},
                   log("forger_" + exchange));
    EXPECT_EQ(run(ground(115, out, {"--spawn", "--quiet", "--plan-exchange", exchange}), "ground_" + exchange), 0)
        << output("ground_" + exchange);
    forger.signal(SIGTERM);
    ASSERT_TRUE(forger.wait(30s).has_value()) << forger.output();
    const int readers = exchange == "relayed" ? 1 : 6;  // the ground station (and the 5 agents)
    EXPECT_NE(forger.output().find("skein_forger: " + std::to_string(readers) + " status readers matched"),
              std::string::npos)
        << exchange << ": " << forger.output();
    EXPECT_EQ(readJsonFile(dir / out / "run_status.json")["completed"], true);
  }
}

}  // namespace skein::test
