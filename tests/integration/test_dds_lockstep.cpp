// The distributed system as users run it, lockstep: skein-ground and skein-agent processes over
// Fast DDS on loopback fly skein-sim's run bit for bit, plans relayed or direct, whatever the QoS
// profile's delays and drops, and through a pause longer than the plans' lifespan.
#include "dds_run_fixture.hpp"

namespace skein::test {

// (a) The demo command (deploy/demo.sh): lockstep, paper_delay, fixed seed, vs skein-sim with the
// same profile and seed: every UAV's x and y at every step within 1e-6 m. Plans relayed in the
// ticks (the lockstep default).
TEST_F(DdsRun, LockstepPaperArrowMatchesSkeinSim) {
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--delay-seed", "7",
                 "--out", (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  ASSERT_EQ(run(ground(11, "dds", {"--spawn", "--clock", "lockstep", "--qos", qos("paper_delay"),
                                   "--delay-seed", "7", "--plots"}),
                "ground"),
            0);
  EXPECT_EQ(readJsonFile(dir / "dds/run_status.json")["plan_exchange"], "relayed");
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(sim.size(), 2000u);
  ASSERT_EQ(dds.size(), sim.size());
  EXPECT_LE(maxPositionDifference(sim, dds), 1e-6);
  EXPECT_EQ(bitwiseDifferences(sim, dds), 0) << "safe mode, lockstep: bit for bit skein-sim's run";
  for (const auto& [key, row] : sim)  // the same delay draws: the same plan ages
    ASSERT_EQ(cell(row, LogColumn::kPlanAgeSteps), cell(dds.at(key), LogColumn::kPlanAgeSteps))
        << key.first << "/" << key.second;
  const auto summary = readJsonFile(dir / "dds/summary.json");
  EXPECT_EQ(summary["mode"], "dds");
  EXPECT_EQ(summary["clock"], "lockstep");
  EXPECT_EQ(summary["qos_profile"], "paper_delay");
  EXPECT_EQ(readJsonFile(dir / "sim/summary.json")["qos_profile"], "paper_delay");
  EXPECT_EQ(summary["steps"], 400);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true);
  expectExact(status);
  // The run's timings are recorded (their values are not checked: no timing in tests): a step
  // latency per step, and the plan delivery latencies the five agents measured (each gets 4
  // plans a step, at most 8000 in all; an agent's last status may be a heartbeat of before its
  // last steps).
  const auto& t = status["timings"];
  EXPECT_GT(t["startup_s"].get<double>(), 0);
  EXPECT_GT(t["steps_wall_s"].get<double>(), 0);
  EXPECT_GT(t["step_latency_us"]["p50"].get<double>(), 0);
  EXPECT_GE(t["step_latency_us"]["p99"].get<double>(), t["step_latency_us"]["p50"].get<double>());
  EXPECT_EQ(t["delivery_latency_us"]["agents"], 5);
  EXPECT_GT(t["delivery_latency_us"]["samples"].get<long>(), 0);
  EXPECT_LE(t["delivery_latency_us"]["samples"].get<long>(), 5 * 4 * 400);
  EXPECT_GE(t["delivery_latency_us"]["p99"].get<double>(), t["delivery_latency_us"]["p50"].get<double>());
  EXPECT_EQ(summary["dds"]["step_latency_us"], t["step_latency_us"]);
  EXPECT_EQ(summary["dds"]["plan_exchange"], "relayed");
  // The harness prints the result table (stdout) and makes the run's figures and report.
  EXPECT_NE(output("ground").find("min separation"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "dds/report.md"));
}

// Paper mode (controller.avoidance: paper) in lockstep: bit for bit skein-sim's run too.
TEST_F(DdsRun, LockstepPaperModeMatchesSkeinSimBitwise) {
  const auto scenario = write("paper_mode.yaml", paperModeArrow()).string();
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("paper_delay"), "--delay-seed", "7",
                 "--out", (dir / "sim").string(), "--no-plots"},
                "sim"),
            0);
  ASSERT_NE(output("sim").find("avoidance paper"), std::string::npos) << output("sim");
  ASSERT_EQ(run(ground(33, "dds", {"--spawn", "--quiet", "--qos", qos("paper_delay"), "--delay-seed", "7"},
                       scenario),
                "ground"),
            0);
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(sim.size(), 2000u);
  EXPECT_EQ(bitwiseDifferences(sim, dds), 0);
  expectExact(readJsonFile(dir / "dds/run_status.json"));
}

// The same with every plan sent directly from agent to agent (skein_plan): the same run.
TEST_F(DdsRun, LockstepDirectPlansMatchSkeinSim) {
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--delay-seed", "7",
                 "--out", (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  ASSERT_EQ(run(ground(31, "dds", {"--spawn", "--quiet", "--qos", qos("paper_delay"), "--delay-seed", "7",
                                   "--plan-exchange", "direct"}),
                "ground"),
            0);
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(dds.size(), sim.size());
  EXPECT_LE(maxPositionDifference(sim, dds), 1e-6);
  for (const auto& [key, row] : sim)
    ASSERT_EQ(cell(row, LogColumn::kPlanAgeSteps), cell(dds.at(key), LogColumn::kPlanAgeSteps))
        << key.first << "/" << key.second;
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["plan_exchange"], "direct");
  expectExact(status);
  EXPECT_EQ(status["timings"]["delivery_latency_us"]["agents"], 5);
}

// (a') Where the neighbours' plans change the trajectories (so that a wrong plan, delay or drop
// would show): lossy profile (delay and drops), fixed seed; plans relayed and direct.
TEST_F(DdsRun, LockstepInteractingUavsMatchSkeinSim) {
  const auto scenario = write("interacting.yaml", interactingScenario()).string();
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("lossy"), "--delay-seed", "11", "--out",
                 (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("ideal"), "--out",
                 (dir / "sim_ideal").string(), "--quiet", "--no-plots"},
                "sim_ideal"),
            0);
  // The test has teeth: the communication model moves these UAVs by more than a metre.
  EXPECT_GT(maxPositionDifference(readLog(dir / "sim/log.csv"), readLog(dir / "sim_ideal/log.csv")), 1.0);
  for (const std::string exchange : {"relayed", "direct"}) {
    SCOPED_TRACE(exchange);
    const std::string out = "dds_" + exchange;
    ASSERT_EQ(run(ground(12, out, {"--spawn", "--qos", qos("lossy"), "--delay-seed", "11", "--quiet",
                                   "--plan-exchange", exchange},
                         scenario),
                  "ground_" + exchange),
              0);
    const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / out / "log.csv");
    ASSERT_EQ(sim.size(), 4u * 120u);
    EXPECT_LE(maxPositionDifference(sim, dds), 1e-6);
    const auto summary = readJsonFile(dir / out / "summary.json");
    int avoiding = 0;
    for (const auto& u : summary["uavs"]) avoiding += u["avoidance_steps"].get<int>();
    EXPECT_GT(avoiding, 0);
    EXPECT_EQ(summary["collisions"], 0);
    const auto status = readJsonFile(dir / out / "run_status.json");
    EXPECT_EQ(status["plan_exchange"], exchange);
    expectExact(status);
    long dropped = 0;
    for (const auto& [id, a] : status["agents"].items()) dropped += a["dropped_plans"].get<long>();
    EXPECT_GT(dropped, 0) << "lossy.xml drops plans";
  }
}

// Two formations head on (the head_on family's shape): each agent flies its own group's reference
// (group 1's from the mission, not the ticks) and the run is skein-sim's bit for bit.
TEST_F(DdsRun, LockstepHeadOnGroupsMatchSkeinSim) {
  ASSERT_TRUE(simAndGroundOf(write("head_on.yaml", headOnGroupsScenario()).string(), 36));
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(sim.size(), 4u * 120u);
  EXPECT_EQ(bitwiseDifferences(sim, dds), 0);
  const auto summary = readJsonFile(dir / "dds/summary.json");
  EXPECT_EQ(summary["collisions"], 0);
  for (const auto& u : summary["uavs"]) {  // each holds its own slot: formed from the start,
    EXPECT_EQ(u["formation_time_s"], 0.0) << u["id"];  // leaves it to pass, and comes back
    EXPECT_GT(u["max_distance_error_after_formation_m"].get<double>(), 1.0) << u["id"];
    EXPECT_LT(u["final_distance_error_m"].get<double>(), 1.0) << u["id"];
  }
  expectExact(readJsonFile(dir / "dds/run_status.json"));
}

// A disturbed world (issue 28: wind, Dryden gusts, measurement noise, plant lags): every agent's
// vehicle flies the Mission's disturbance, seeded by its id, so the run is skein-sim's bit for
// bit and both label it.
TEST_F(DdsRun, LockstepDisturbedWorldMatchesSkeinSim) {
  std::ifstream in(kArrow);
  std::stringstream ss;
  ss << in.rdbuf();
  const auto scenario =
      write("disturbed.yaml", ss.str() + "\ndisturbance: {wind_mps: 12, wind_from_deg: 200, "
                                         "turbulence: moderate, position_noise_m: 3, "
                                         "heading_noise_deg: 0.5, speed_noise_mps: 0.5, "
                                         "tau_v_s: 4, tau_gamma_s: 0.8, seed: 11}\n")
          .string();
  ASSERT_TRUE(simAndGroundOf(scenario, 37));
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(sim.size(), 2000u);
  EXPECT_EQ(bitwiseDifferences(sim, dds), 0);
  for (const char* which : {"sim", "dds"}) {
    const auto d = readJsonFile(dir / which / "summary.json")["disturbance"];
    EXPECT_EQ(d["wind_mps"], 12.0) << which;
    EXPECT_EQ(d["turbulence"], "moderate") << which;
    EXPECT_EQ(d["seed"], 11) << which;
  }
  expectExact(readJsonFile(dir / "dds/run_status.json"));
}

// Lockstep slower than real time: one agent is stopped (SIGSTOP) for 4 s mid-run, longer than the
// plans' 3 s lifespan (direct plans: those have one). Nothing expires silently: the run is still
// the simulator's, step by step.
TEST_F(DdsRun, LockstepSurvivesAPauseLongerThanThePlanLifespan) {
  const auto scenario = longArrow("1000");  // 2000 steps
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("paper_delay"), "--out",
                 (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(30, id, {"--qos", qos("paper_delay")}),
                                               log("agent" + std::to_string(id))));
  Process g(ground(30, "dds", {"--quiet", "--qos", qos("paper_delay"), "--plan-exchange", "direct", "--plan-timeout-s", "60",
                               "--heartbeat-timeout-s", "60", "--step-timeout-s", "60"},
                   scenario),
            log("ground"));
  std::this_thread::sleep_for(2s);
  agents[2]->signal(SIGSTOP);
  std::this_thread::sleep_for(4s);
  agents[2]->signal(SIGCONT);
  ASSERT_EQ(g.wait(120s), std::optional<int>(0)) << g.output();
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  EXPECT_LE(maxPositionDifference(readLog(dir / "sim/log.csv"), readLog(dir / "dds/log.csv")), 1e-6);
  expectExact(readJsonFile(dir / "dds/run_status.json"));
}

// (b) Swapping the QoS file is the only change: fixed2 -> every plan used is 3 steps old.
TEST_F(DdsRun, Fixed2ProfileUsesPlansExactlyThreeStepsOld) {
  ASSERT_EQ(run(ground(13, "out", {"--spawn", "--qos", qos("fixed2"), "--quiet"}), "ground"), 0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["qos_profile"], "fixed2");
  for (const auto& u : s["uavs"]) {
    SCOPED_TRACE("UAV " + std::to_string(u["id"].get<int>()));
    ASSERT_EQ(u["plan_age_steps"].size(), 1u) << u["plan_age_steps"].dump();
    EXPECT_TRUE(u["plan_age_steps"].contains("3")) << u["plan_age_steps"].dump();
  }
}

TEST_F(DdsRun, IdealProfileUsesPlansExactlyOneStepOld) {
  ASSERT_EQ(run(ground(14, "out", {"--spawn", "--qos", qos("ideal"), "--quiet"}), "ground"), 0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["qos_profile"], "ideal");
  for (const auto& u : s["uavs"]) {
    SCOPED_TRACE("UAV " + std::to_string(u["id"].get<int>()));
    ASSERT_EQ(u["plan_age_steps"].size(), 1u) << u["plan_age_steps"].dump();
    EXPECT_TRUE(u["plan_age_steps"].contains("1")) << u["plan_age_steps"].dump();
  }
}

TEST_F(DdsRun, LossyProfileHasNoCollisions) {
  ASSERT_EQ(run(ground(15, "out", {"--spawn", "--qos", qos("lossy"), "--quiet"}), "ground"), 0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["qos_profile"], "lossy");
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_EQ(s["steps"], 400);
  const auto status = readJsonFile(dir / "out/run_status.json");
  long dropped = 0;
  for (const auto& [id, a] : status["agents"].items()) dropped += a["dropped_plans"].get<long>();
  EXPECT_GT(dropped, 0);
}

}  // namespace skein::test
