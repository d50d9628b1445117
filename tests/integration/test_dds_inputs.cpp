// What the distributed system is given: obstacle map updates mid-run, a large roster, the
// discovery server profile, invalid samples from another participant, and bad input.
#include "dds_run_fixture.hpp"

namespace skein::test {

// The obstacle map is durable and revisioned: an update reaches the agents mid-run, from the
// step it is meant for (lockstep: exactly that step).
TEST_F(DdsRun, ObstacleMapUpdateReachesAgentsMidRun) {
  const auto scenario = write("update.yaml",
                              "name: update\nduration_s: 10\ndt_s: 0.5\nhorizon: 5\n"
                              "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
                              "uavs:\n"
                              "  - {id: 1, offset_m: [0, 0], initial: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
                              "  - {id: 2, offset_m: [-800, 0], initial: {x_m: 0, y_m: 800, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n")
                            .string();
  const auto obstacles = write("obstacles.yaml", "obstacles:\n  - {x_m: 2200, y_m: 0, radius_m: 200}\n").string();
  ASSERT_EQ(run(ground(21, "out", {"--spawn", "--quiet", "--obstacles-at", "10:" + obstacles}, scenario), "ground"), 0);
  const Log rows = readLog(dir / "out/log.csv");
  ASSERT_EQ(rows.size(), 40u);
  for (long k = 0; k < 10; ++k) EXPECT_EQ(cell(rows.at({k, 1}), LogColumn::kObstacleActive), "0") << k;
  EXPECT_EQ(cell(rows.at({10, 1}), LogColumn::kObstacleActive), "1");
  EXPECT_EQ(cell(rows.at({10, 2}), LogColumn::kObstacleActive), "0");  // 800 m to the side
}

// Discovery finds every agent of a large run (unicast initial peers on loopback, sized by
// maxInitialPeersRange): 32 agents.
TEST_F(DdsRun, LargeRunFindsEveryAgent) {
  const int n = 32;
  const auto scenario = write("many.yaml", manyUavScenario(n, 5)).string();
  // Direct plans: every agent matches every other one's plan endpoints (32 x 31 pairs).
  ASSERT_EQ(run(ground(22, "out", {"--spawn", "--quiet", "--timeout-s", "120", "--plan-exchange", "direct"}, scenario),
                "ground"),
            0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["uav_count"], n);
  EXPECT_EQ(readLog(dir / "out/log.csv").size(), static_cast<std::size_t>(n) * 10);
  expectExact(readJsonFile(dir / "out/run_status.json"));
}

// deploy/dds/discovery-server.xml against a local fast-discovery-server (fastdds-tools), on a
// port of this test's own (a copy of the profile with that port).
TEST_F(DdsRun, DiscoveryServerProfileRunsThePaperArrow) {
  const std::string server = "/usr/bin/fast-discovery-server";
  if (!fs::exists(server)) GTEST_SKIP() << server << " not installed (Debian fastdds-tools)";
  std::ifstream in(source("deploy/dds/discovery-server.xml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto pos = text.find("<port>11811</port>");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 18, "<port>11828</port>");
  const auto profile = write("ds.xml", text).string();
  Process ds({server, "-i", "0", "-l", "127.0.0.1", "-p", "11828"}, log("server"));
  // Direct plans: the agents' plan endpoints find each other through the server too.
  ASSERT_EQ(run(ground(28, "out", {"--spawn", "--quiet", "--dds", profile, "--plan-exchange", "direct"}), "ground"),
            0);
  EXPECT_EQ(readJsonFile(dir / "out/summary.json")["steps"], 400);
  ds.signal(SIGINT);  // fast-discovery-server removes its /dev/shm segments on SIGINT only
  ds.wait(5s);
}

// Samples with non-finite or out-of-range fields (from another participant, with the run's id)
// are dropped and counted, never used: the run is still bitwise the simulator's. Direct plans:
// the agents read skein_plan, where the rogue writes bad plans; relayed: the ground station
// checks the plan inside every telemetry sample before it relays it.
TEST_F(DdsRun, InvalidSamplesAreDroppedCountedAndNeverUsed) {
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--out",
                 (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  for (const std::string exchange : {"direct", "relayed"}) {
    SCOPED_TRACE(exchange);
    Process rogue({SKEIN_ROGUE_BIN, "--domain", "29", "--dds", source("deploy/dds/loopback.xml"), "--qos",
                   qos("paper_delay")},
                  log("rogue_" + exchange));
    const std::string out = "dds_" + exchange;
    ASSERT_EQ(run(ground(29, out, {"--spawn", "--quiet", "--qos", qos("paper_delay"), "--plan-exchange", exchange}),
                  "ground_" + exchange),
              0);
    rogue.signal(SIGTERM);
    EXPECT_TRUE(rogue.wait(30s).has_value()) << rogue.output();
    EXPECT_LE(maxPositionDifference(readLog(dir / "sim/log.csv"), readLog(dir / out / "log.csv")), 1e-6);
    const auto status = readJsonFile(dir / out / "run_status.json");
    EXPECT_GT(status["ground_invalid_samples"].get<long>(), 0) << status.dump();
    // The rogue's "telemetry" of UAV 2, whose only fault is its plan, was dropped.
    EXPECT_GT(status["ground_invalid_by_source"].value("telemetry:2", 0), 0) << status.dump();
    long agents_invalid = 0;
    for (const auto& [id, a] : status["agents"].items()) {
      agents_invalid += a["invalid_samples"].get<long>();
      EXPECT_EQ(a["missing_plans"], 0);
    }
    if (exchange == "direct") EXPECT_GT(agents_invalid, 0) << status.dump();
  }
}

// Bad input: a clear error naming the file / key / value, a non-zero exit, no crash.
TEST_F(DdsRun, AgentWhoseIdIsNotInTheMissionSaysSo) {
  Process a(agent(25, 9), log("agent"));
  const int code = run(ground(25, "out", {"--timeout-s", "3"}), "ground");
  EXPECT_EQ(code, 1);
  EXPECT_EQ(readJsonFile(dir / "out/run_status.json")["missing_ids"], nlohmann::json::array({1, 2, 3, 4, 5}));
  EXPECT_EQ(a.wait(20s), std::optional<int>(2));
  EXPECT_NE(a.output().find("UAV id 9 is not in mission"), std::string::npos) << a.output();
}

// One communication model per run (issue 28): an agent started with another --qos than the
// ground station refuses the mission, naming both, and the ground station ends the run with its
// reason instead of writing results labelled with its own profile.
TEST_F(DdsRun, AgentWithAnotherCommunicationModelRefusesTheMission) {
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(
        agent(38, id, {"--qos", qos(id == 3 ? "ideal" : "paper_delay")}), log("agent" + std::to_string(id))));
  const int code = run(ground(38, "out", {"--qos", qos("paper_delay"), "--timeout-s", "20"}), "ground");
  EXPECT_NE(code, 0);
  EXPECT_EQ(agents[2]->wait(20s), std::optional<int>(2));
  EXPECT_NE(agents[2]->output().find("--qos ideal (d 0..0, drop 0, seed"), std::string::npos)
      << agents[2]->output();
  EXPECT_NE(agents[2]->output().find("is not the mission's paper_delay (d 0..2"), std::string::npos);
  EXPECT_NE(output("ground").find("UAV 3 failed"), std::string::npos) << output("ground");
  EXPECT_FALSE(fs::exists(dir / "out/summary.json")) << "no results labelled with one model";
}

TEST_F(DdsRun, BadProfileFilesAreRefusedNamingFileKeyAndValue) {
  std::ifstream in(qos("paper_delay"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string key = "<name>skein.delay.max_steps</name>\n            <value>2</value>";
  const auto pos = text.find(key);
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, key.size(), "<name>skein.delay.max_steps</name>\n            <value>-3</value>");
  const auto bad_qos = write("bad_qos.xml", text).string();
  for (const auto& argv : {ground(26, "out", {"--qos", bad_qos}),
                           std::vector<std::string>{bin("skein-sim"), "--scenario", kArrow, "--qos", bad_qos,
                                                    "--out", (dir / "out").string(), "--no-plots"},
                           agent(26, 1, {"--qos", bad_qos})}) {
    Process p(argv, log("bad"));
    EXPECT_EQ(p.wait(30s), std::optional<int>(2)) << p.output();
    const std::string out = p.output();
    EXPECT_NE(out.find("bad_qos.xml"), std::string::npos) << out;
    EXPECT_NE(out.find("skein.delay.max_steps"), std::string::npos) << out;
    EXPECT_NE(out.find("-3"), std::string::npos) << out;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
  // Relayed plans ride on the lockstep ticks: refused with the realtime clock.
  Process relayed(ground(26, "out", {"--clock", "realtime", "--plan-exchange", "relayed"}), log("relayed"));
  EXPECT_EQ(relayed.wait(30s), std::optional<int>(2)) << relayed.output();
  EXPECT_NE(relayed.output().find("--plan-exchange relayed needs --clock lockstep"), std::string::npos)
      << relayed.output();
  Process missing(agent(26, 1, {"--dds", (dir / "nope.xml").string()}), log("missing"));
  EXPECT_EQ(missing.wait(30s), std::optional<int>(2));
  EXPECT_NE(missing.output().find("nope.xml"), std::string::npos) << missing.output();
  // A transport profile that would fall back to Fast DDS's built-in transports is refused.
  const auto builtin = write("builtin.xml",
                             "<?xml version=\"1.0\"?>\n<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
                             "<profiles><participant profile_name=\"skein_participant\"><rtps><name>x</name>"
                             "</rtps></participant></profiles></dds>\n")
                           .string();
  Process b(agent(26, 1, {"--dds", builtin}), log("builtin"));
  EXPECT_EQ(b.wait(30s), std::optional<int>(2));
  EXPECT_NE(b.output().find("useBuiltinTransports"), std::string::npos) << b.output();
}

}  // namespace skein::test
