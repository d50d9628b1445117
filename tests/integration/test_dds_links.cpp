// Communication models beyond whole steps over real DDS (domains 39, 50, 51, 52): latency with
// jitter, bursty loss, outages and loss with range (deploy/qos/{degraded,wifi,radio_far}.xml) age
// and lose the same plans in the agents as in skein-sim, and in realtime the plans are used at the
// ages the model gives them.
#include "dds_run_fixture.hpp"

namespace skein::test {

namespace {
std::string disturbedArrow() {
  std::ifstream in(kArrow);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str() + "\ndisturbance: {wind_mps: 15, wind_from_deg: 250, turbulence: moderate, "
                    "position_noise_m: 2, seed: 3}\n";
}

// Plans used at age 1: under 1 s of latency only the start manoeuvres' (stamp -1) at step 0, which
// every UAV computes itself, one per pair.
int startPlanUses(const nlohmann::json& summary) {
  return summary["communication"]["plan_age_steps"].value("1", 0);
}

// Share of each age among all usable plans of a summary's `communication`.
std::map<int, double> ageShares(const nlohmann::json& summary) {
  std::map<int, double> share;
  double total = 0;
  for (const auto& [age, n] : summary["communication"]["plan_age_steps"].items()) {
    share[std::stoi(age)] = n.get<double>();
    total += n.get<double>();
  }
  for (auto& [age, s] : share) s /= total;
  return share;
}
}  // namespace

// Lockstep under `model` in wind: the agents are skein-sim's bit for bit, plan ages and
// predictions included, and so is the communication section of the summary.
class DdsLinks : public DdsRun {
 protected:
  void expectLockstepIsSkeinSims(const std::string& scenario, const char* model, int domain);
};

void DdsLinks::expectLockstepIsSkeinSims(const std::string& scenario, const char* model, int domain) {
  DdsLinks& t = *this;
  ASSERT_TRUE(t.simAndGroundOf(scenario, domain, model));
  const Log sim = readLog(t.dir / "sim/log.csv"), dds = readLog(t.dir / "dds/log.csv");
  ASSERT_EQ(sim.size(), 2000u);
  EXPECT_EQ(bitwiseDifferences(sim, dds), 0);
  int compared = 0;
  for (const auto& [key, row] : sim) {
    ASSERT_EQ(cell(row, LogColumn::kPlanAgeSteps), cell(dds.at(key), LogColumn::kPlanAgeSteps)) << key.first;
    ASSERT_EQ(cell(row, LogColumn::kPredictions), cell(dds.at(key), LogColumn::kPredictions)) << key.first;
    compared += !cell(row, LogColumn::kPredictions).empty();
  }
  EXPECT_GT(compared, 1000);  // the plans in use were compared, not only empty cells
  const auto s = readJsonFile(t.dir / "sim/summary.json"), d = readJsonFile(t.dir / "dds/summary.json");
  EXPECT_EQ(s["qos_profile"], model);
  EXPECT_EQ(d["qos_profile"], model);
  EXPECT_EQ(s["communication"]["prediction_error_m"], d["communication"]["prediction_error_m"]);
  EXPECT_EQ(s["communication"]["plans_lost"], d["communication"]["plans_lost"]);
  EXPECT_GT(s["communication"]["plans_lost"].get<int>(), 0);
}

// degraded.xml: 1 s +- 0.3 s latency, 20 % lost in 2 s bursts; no plan is used at age 1.
TEST_F(DdsLinks, LockstepUnderDegradedLinksMatchesSkeinSim) {
  expectLockstepIsSkeinSims(write("degraded_wind.yaml", disturbedArrow()).string(), "degraded", 39);
  EXPECT_LE(startPlanUses(readJsonFile(dir / "sim/summary.json")), 5 * 4)
      << "a plan 1 s late is never used at the next step (only the start manoeuvres at step 0)";
}

// wifi.xml (latency, independent loss, fades, range) and radio_far.xml (outages too).
TEST_F(DdsLinks, LockstepUnderWifiAndFarRadioLinksMatchesSkeinSim) {
  const auto scenario = write("links_wind.yaml", disturbedArrow()).string();
  expectLockstepIsSkeinSims(scenario, "wifi", 51);
  fs::remove_all(dir / "sim");
  fs::remove_all(dir / "dds");
  expectLockstepIsSkeinSims(scenario, "radio_far", 52);
}

// Realtime (x8) under degraded.xml: the run completes and the plans are used at the model's
// ages (no plan before it is due; the ages of the lockstep run within a few percent).
TEST_F(DdsLinks, RealtimeUnderDegradedLinksUsesPlansAtTheModelsAges) {
  const auto scenario = write("degraded_wind.yaml", disturbedArrow()).string();
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("degraded"), "--out",
                 (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  ASSERT_EQ(run(ground(50, "rt", {"--spawn", "--clock", "realtime", "--time-scale", "8", "--qos",
                                  qos("degraded"), "--quiet"},
                       scenario),
                "ground"),
            0);
  const auto rt = readJsonFile(dir / "rt/summary.json");
  EXPECT_EQ(rt["qos_profile"], "degraded");
  EXPECT_EQ(rt["collisions"], 0);
  const auto model = ageShares(readJsonFile(dir / "sim/summary.json")), real = ageShares(rt);
  EXPECT_LE(startPlanUses(rt), 5 * 4) << "no plan used before it is due (the start manoeuvres at step 0 are no message)";
  for (const auto& [age, share] : model)
    EXPECT_NEAR(real.count(age) ? real.at(age) : 0.0, share, 0.05) << "age " << age;
}

}  // namespace skein::test
