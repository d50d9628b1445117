// A ground station lost mid-run and restarted with --resume DIR: the agents (started by hand with
// --ground-timeout-s) hold, then fly on with the new one's ticks, and the run's log.csv is
// skein-sim's bit for bit; a folder that cannot be resumed is refused (exit 7) with the reason.
// Domains 67..72.
#include "dds_run_fixture.hpp"

namespace skein::test {
namespace {

constexpr int kResumeRefused = 7;  // kExitResumeRefused

class GroundResume : public DdsRun {
 protected:
  // Five agents started by hand, a ground station SIGKILLed after 100 steps of 4000 and
  // restarted with --resume (`losses` times: each resumed one is killed 100 steps later, but the
  // last): the run completes, bit for bit skein-sim's.
  void killAndResume(int domain, const std::vector<std::string>& ground_extra,
                     const std::vector<std::string>& run_extra = {}, int losses = 1) {
    const std::string scenario = longArrow("2000");  // 4000 steps
    const std::vector<std::string> model = {"--qos", qos("paper_delay")};
    std::vector<std::unique_ptr<Process>> agents;
    for (int id = 1; id <= 5; ++id) {
      std::vector<std::string> extra = model;
      extra.insert(extra.end(), {"--ground-timeout-s", "60"});
      agents.push_back(std::make_unique<Process>(agent(domain, id, extra), log("agent" + std::to_string(id))));
    }
    std::vector<std::string> g_args = model;
    g_args.insert(g_args.end(), {"--delay-seed", "7", "--quiet"});
    g_args.insert(g_args.end(), ground_extra.begin(), ground_extra.end());
    g_args.insert(g_args.end(), run_extra.begin(), run_extra.end());
    const std::vector<std::string> resumed = {bin("skein-ground"), "--resume", (dir / "dds").string(), "--quiet",
                                              "--no-plots"};
    for (int loss = 0; loss < losses; ++loss) {
      const std::size_t before = loss == 0 ? 1 : lineCount(dir / "dds/log.csv");
      Process g(loss == 0 ? ground(domain, "dds", g_args, scenario) : resumed, log("ground" + std::to_string(loss)));
      ASSERT_TRUE(waitForLineCount(dir / "dds/log.csv", before + 5 * 100)) << g.output();
      ASSERT_TRUE(g.running()) << "the run ended before it could be killed mid-run:\n" << g.output();
      g.signal(SIGKILL);
      ASSERT_TRUE(g.wait(10s).has_value());
    }
    const auto lost = readJsonFile(dir / "dds/run_status.json");
    ASSERT_EQ(lost["state"], "running");
    ASSERT_LT(lineCount(dir / "dds/log.csv"), 1u + 5 * 4000);
    // The agents hold (a lost ground station ends them after 3 s without --ground-timeout-s).
    std::this_thread::sleep_for(4s);
    for (auto& a : agents) ASSERT_TRUE(a->running()) << a->output();

    EXPECT_EQ(run(resumed, "resumed"), 0);
    for (auto& a : agents) EXPECT_EQ(a->wait(30s), 0) << a->output();
    std::vector<std::string> sim_args = {bin("skein-sim"), "--scenario", scenario, "--qos", qos("paper_delay"),
                                         "--delay-seed", "7", "--out", (dir / "sim").string(), "--quiet", "--no-plots"};
    sim_args.insert(sim_args.end(), run_extra.begin(), run_extra.end());
    ASSERT_EQ(run(sim_args, "sim"), 0);
    // Every step once (no row twice, none missing), every UAV's state and command bit for bit.
    EXPECT_EQ(lineCount(dir / "dds/log.csv"), 1u + 5 * 4000);
    const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
    ASSERT_EQ(sim.size(), 5u * 4000);
    EXPECT_EQ(bitwiseDifferences(sim, dds), 0);
    for (const auto& [key, row] : sim)
      ASSERT_EQ(cell(row, LogColumn::kPlanAgeSteps), cell(dds.at(key), LogColumn::kPlanAgeSteps))
          << key.first << "/" << key.second;

    expectTheResumedRunsFiles(lost, losses);
  }

  // run_status.json and summary.json of a run resumed after `losses` losses: the lost run's
  // (`lost`, its last status), complete, every outage listed.
  void expectTheResumedRunsFiles(const nlohmann::json& lost, int losses) {
    const auto status = readJsonFile(dir / "dds/run_status.json");
    EXPECT_EQ(status["completed"], true);
    EXPECT_EQ(status["run_id"], lost["run_id"]);
    EXPECT_EQ(status["mission_id"], lost["mission_id"]);
    expectExact(status);
    ASSERT_EQ(status["ground_outages"].size(), static_cast<std::size_t>(losses)) << status.dump(2);
    long previous = 0;
    for (const auto& outage : status["ground_outages"]) {
      EXPECT_GE(outage["from_step"].get<long>(), previous + 100);
      EXPECT_GE(outage["resumed_at_step"].get<long>(), outage["from_step"].get<long>());
      EXPECT_LE(outage["resumed_at_step"].get<long>(), outage["from_step"].get<long>() + 2);
      EXPECT_GT(outage["wall_s"].get<double>(), 0);
      previous = outage["from_step"].get<long>();
    }
    const auto summary = readJsonFile(dir / "dds/summary.json");
    EXPECT_EQ(summary["steps"], 4000);  // the whole run, not the resumed part
    EXPECT_EQ(summary["ground_outages"], status["ground_outages"]);
    EXPECT_EQ(summary["collisions"], readJsonFile(dir / "sim/summary.json")["collisions"]);
  }
};

// Plans relayed in the ticks (the lockstep default): the first tick carries the plans of a step
// that is in log.csv already, from the agents' telemetry history.
TEST_F(GroundResume, AGroundStationKilledMidRunIsResumedAndTheRunIsSkeinSimsBitForBit) {
  killAndResume(67, {});
  EXPECT_EQ(readJsonFile(dir / "dds/run_status.json")["plan_exchange"], "relayed");
}

// The resumed ground station is lost too, and resumed again: both outages listed, the same run.
TEST_F(GroundResume, AResumedGroundStationLostInItsTurnIsResumedAgain) {
  killAndResume(71, {}, {}, 2);
  EXPECT_EQ(readJsonFile(dir / "dds/run_status.json")["plan_exchange"], "relayed");
}

TEST_F(GroundResume, WithDirectPlansTooTheResumedRunIsSkeinSimsBitForBit) {
  killAndResume(69, {"--plan-exchange", "direct"});
  EXPECT_EQ(readJsonFile(dir / "dds/run_status.json")["plan_exchange"], "direct");
}

// Obstacle maps: one in force from before the kill (not published again, its revision kept), one
// from after it (published by the resumed ground station before its step's tick).
TEST_F(GroundResume, ObstacleMapUpdatesBeforeAndAfterTheResumeAreFlownAsInSkeinSim) {
  const auto ahead = write("ahead.yaml", "obstacles:\n  - {x_m: 14000, y_m: 4300, radius_m: 300}\n").string();
  const auto none = write("none.yaml", "obstacles: []\n").string();
  killAndResume(70, {}, {"--obstacles-at", "20:" + ahead, "--obstacles-at", "3000:" + none});
  const auto summary = readJsonFile(dir / "dds/summary.json");
  EXPECT_EQ(summary["obstacle_maps"], readJsonFile(dir / "sim/summary.json")["obstacle_maps"]);
}

class ResumeRefusal : public DdsRun {
 protected:
  // A folder as a lost ground station leaves it: run_status.json saying "running", log.csv's header.
  fs::path lostRun(nlohmann::json change = nlohmann::json::object()) {
    const fs::path out = dir / "lost";
    fs::create_directories(out);
    nlohmann::json status = {
        {"state", "running"}, {"completed", false}, {"run_id", "4242"}, {"mission_id", "arrow-host-1"},
        {"resume",
         {{"scenario", kArrow}, {"scenario_fnv1a", arrowFingerprint()}, {"clock", "lockstep"}, {"time_scale", 1.0}, {"qos", qos("ideal")},
          {"dds", source("deploy/dds/loopback.xml")}, {"domain", 68}, {"spawn", false}, {"step_timeout_s", 10.0},
          {"plan_timeout_s", 2.0}, {"heartbeat_timeout_s", 3.0}, {"rejoin_timeout_s", 10.0}, {"plan_exchange", "relayed"},
          {"delay_seed", nullptr}, {"obstacles_at", nlohmann::json::array()}}}};
    status.merge_patch(change);
    std::ofstream(out / "run_status.json") << status.dump(2);
    std::ofstream(out / "log.csv") << logCsvHeaderText();
    return out;
  }
  // paper_arrow.yaml's FNV-1a, as skein-ground keeps it in "resume".
  static std::string arrowFingerprint() {
    std::ifstream in(kArrow, std::ios::binary);
    std::uint64_t h = 1469598103934665603ull;
    for (char c; in.get(c);) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return text;
  }
  static std::string logCsvHeaderText() {
    std::string h;
    for (std::size_t i = 0; i < kLogColumnCount; ++i) h += std::string(i ? "," : "") + kLogColumnNames[i];
    return h + "\n";
  }
  // skein-ground --resume DIR EXTRA...: its exit code; `said` what it printed.
  int resume(const fs::path& out, std::vector<std::string> extra, std::string& said) {
    std::vector<std::string> argv = {bin("skein-ground"), "--resume", out.string(), "--no-plots"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    const int code = run(argv, "resume");
    said = output("resume");
    return code;
  }
};

TEST_F(ResumeRefusal, ACompletedRunAnotherRunIdARealtimeRunWithoutItsClockAChangedScenarioAndBadFilesAreRefused) {
  std::string said;
  EXPECT_EQ(resume(lostRun({{"state", "completed"}}), {}, said), kResumeRefused);
  EXPECT_NE(said.find("run_status.json: the run is complete: nothing to resume"), std::string::npos) << said;

  EXPECT_EQ(resume(lostRun(), {"--run-id", "99"}, said), kResumeRefused);
  EXPECT_NE(said.find("is run 4242, not run 99 (--run-id)"), std::string::npos) << said;

  // A realtime run lost before its clock started: nothing flew yet.
  EXPECT_EQ(resume(lostRun({{"resume", {{"clock", "realtime"}}}}), {}, said), kResumeRefused);
  EXPECT_NE(said.find("a realtime run without \"start_time_ns\" (step 0's time)"), std::string::npos) << said;

  EXPECT_EQ(resume(lostRun({{"resume", {{"scenario_fnv1a", "0123456789abcdef"}}}}), {}, said), kResumeRefused);
  EXPECT_NE(said.find("paper_arrow.yaml changed since the run started"), std::string::npos) << said;

  const fs::path out = lostRun();
  std::ofstream(out / "log.csv", std::ios::app) << "0,0,1,not a row\n";
  EXPECT_EQ(resume(out, {}, said), kResumeRefused);
  EXPECT_NE(said.find("log.csv:2: 4 columns, expected"), std::string::npos) << said;

  std::ofstream(out / "run_status.json") << "{\"state\": \"runn";  // cut mid-write (never: it is atomic)
  EXPECT_EQ(resume(out, {}, said), kResumeRefused);
  EXPECT_NE(said.find("run_status.json: not a JSON object"), std::string::npos) << said;

  fs::remove(out / "run_status.json");
  EXPECT_EQ(resume(out, {}, said), kResumeRefused);
  EXPECT_NE(said.find("run_status.json: missing"), std::string::npos) << said;
  // With --resume, the run's own options come from the run: giving one is a usage error.
  EXPECT_NE(run({bin("skein-ground"), "--resume", out.string(), "--clock", "realtime"}, "usage"), 0);
  EXPECT_NE(output("usage").find("excludes"), std::string::npos) << output("usage");
}

}  // namespace
}  // namespace skein::test
