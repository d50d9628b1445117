// The sharp-turn roll verdict of report.md on synthetic run data: the paper's claim is
// that the roll of UAV 4 (Fig. 9) saturates, so the verdict judges UAV 4 whatever the other UAVs
// do, and says why when the claim is not reproduced, from the slots' geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <initializer_list>
#include <string>

#include "plot_internal.hpp"

namespace {

using skein::plots::LogRow;
using skein::plots::RunData;

constexpr double kDeg = M_PI / 180;

// The paper's arrow, its reference (150 m/s) and the sharp turn w_r on (100, 150] s; every UAV
// commands roll_deg(id, t) (the plant's state does not matter to the verdict).
RunData sharpTurnRun(double w, const std::function<double(int, double)>& roll_deg,
                     const std::vector<int>& ids = {1, 2, 3, 4, 5}) {
  RunData d;
  d.name = "synthetic_sharp_turn";
  d.summary = nlohmann::json::object();
  d.have_scenario = true;
  d.dt_s = 0.5;
  d.t_end_s = 200;
  skein::ReferenceDefinition ref;
  ref.x_m = 3000;
  ref.y_m = 4000;
  ref.heading_rad = 90 * kDeg;
  ref.speed_mps = 150;
  ref.turns = {{100, 150, w}};
  d.reference = ref;
  d.turns = ref.turns;
  const std::map<int, skein::FormationOffset> arrow = {
      {1, {0, 577}}, {2, {-250, 144}}, {3, {250, 144}}, {4, {-500, -288}}, {5, {500, -288}}};
  for (int id : ids) {
    d.offsets[id] = arrow.at(id);
    d.ids.push_back(id);
    for (int k = 0; k <= 400; ++k) {
      LogRow r;
      r.step = k;
      r.t_s = k * d.dt_s;
      r.id = id;
      r.speed_mps = r.cmd_speed_mps = 150;
      r.cmd_roll_rad = r.roll_rad = roll_deg(id, r.t_s) * kDeg;
      r.distance_error_m = 1;
      d.by_uav[id].push_back(r);
    }
  }
  d.uav_id = d.by_uav.count(4) ? 4 : ids.back();
  return d;
}

std::string rollVerdict(const RunData& d) {
  const std::string report = skein::plots::reportMarkdown(d, skein::PlotOptions{}, {});
  const auto at = report.find("Roll saturates in the sharp turn");
  EXPECT_NE(at, std::string::npos) << report;
  if (at == std::string::npos) return "";
  const auto start = report.rfind("\n- ", at) + 1;
  return report.substr(start, report.find('\n', at) - start);
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Every part is in the verdict line `v`.
void expectParts(const std::string& v, std::initializer_list<const char*> parts) {
  for (const char* part : parts) EXPECT_TRUE(has(v, part)) << "no '" << part << "' in\n" << v;
}

// In the turn only: t in (100, 150].
bool inTurn(double t) { return t > 100 && t <= 150; }

}  // namespace

TEST(SharpTurnRollVerdict, Uav4AtTheBoundPasses) {
  // UAV 4 at the bound on (120, 125] s (10 steps); UAV 1 too, briefly; the others below it.
  const RunData d = sharpTurnRun(-0.03, [](int id, double t) {
    if (!inTurn(t)) return 0.0;
    if (id == 4 && t > 120 && t <= 125) return -30.0;
    if (id == 1 && t <= 102) return -30.0;
    return -24.0;
  });
  const std::string v = rollVerdict(d);
  EXPECT_FALSE(has(v, "not reproduced")) << v;
  expectParts(v, {"- **PASS** Roll saturates in the sharp turn",
                  "UAV 4's commanded roll is at ±30° for 10 steps (5.0 s, first at t = 120.5 s)",
                  "other UAVs at the bound: 1 (2.0 s, first at t = 100.5 s).",
                  // Its slot is inside the left turn and needs less than the bound.
                  "on the inside of this left turn) needs 22.5° in the steady turn"});
}

TEST(SharpTurnRollVerdict, Uav4BelowTheBoundWhileOthersSaturateIsNotReproduced) {
  // As in paper mode: UAVs 1-3 at the bound at the turn's onset, UAV 4 flies 22°, UAV 5 26°.
  const RunData d = sharpTurnRun(-0.03, [](int id, double t) {
    if (!inTurn(t)) return 0.0;
    if (id <= 3 && t <= 100 + id) return -30.0;  // UAV 1 2 steps, 2 4 steps, 3 6 steps
    if (id == 4) return -22.0;
    if (id == 5) return -26.0;
    return -25.0;
  });
  const std::string v = rollVerdict(d);
  EXPECT_FALSE(has(v, "**PASS**")) << v;
  EXPECT_FALSE(has(v, " 5 (")) << v;
  expectParts(v, {
      "- **FAIL** Roll saturates in the sharp turn", "not reproduced for UAV 4",
      "UAV 4's largest |γ^c| is 22.0°, below the ±30° bound",
      "other UAVs at the bound: 1 (1.0 s, first at t = 100.5 s), "
      "2 (2.0 s, first at t = 100.5 s), 3 (3.0 s, first at t = 100.5 s).",
      // Why, computed from the reference and the offsets: UAV 4's slot flies at
      // |(150 - 15) f + 8.64 r| = 135.3 m/s and needs atan(135.3 * 0.03 / 9.81) = 22.5°; the
      // reference point needs atan(150 * 0.03 / 9.81) = 24.6°, UAV 5's slot (165.2 m/s) 26.8°,
      // and a slot needs 30° only above 9.81 tan 30° / 0.03 = 188.8 m/s.
      "Why: UAV 4's slot (500 m left of and 288 m behind the reference point) is on the inside "
      "of this left turn",
      "= 135.3 m/s and needs atan(v·w_r / g) = 22.5°", "the reference point needs 24.6°",
      "the most any slot needs is 26.8°, UAV 5's", "188.8 m/s",
      // The heading steps at the onset: atan(0.03 * 577 / 150) = 6.6° into the turn for UAV 1,
      // atan(0.03 * 288 / 135) = 3.7° out of it for UAV 4.
      "UAV 1 6.6° into the turn", "UAV 4 3.7° out of the turn",
      "In the mirrored turn (w_r = +0.03 rad/s) UAV 4's slot would be on the outside and need "
      "26.8°, still below the bound"});
}

TEST(SharpTurnRollVerdict, MirroredTurnPutsUav4OnTheOutside) {
  const RunData d = sharpTurnRun(0.03, [](int id, double t) {
    if (!inTurn(t)) return 0.0;
    return id == 4 ? 26.6 : id == 2 ? 30.0 : 24.0;
  });
  expectParts(rollVerdict(d),
              {"- **FAIL**", "UAV 4's largest |γ^c| is 26.6°", "other UAVs at the bound: 2 (",
               "on the outside of this right turn", "needs atan(v·w_r / g) = 26.8°",
               "would be on the inside and need 22.5°"});
}

TEST(SharpTurnRollVerdict, EveryOtherUavAtTheBoundIsNoPassForUav4) {
  const RunData d = sharpTurnRun(-0.03, [](int id, double t) {
    return inTurn(t) ? (id == 4 ? -29.0 : -30.0) : 0.0;
  });
  expectParts(rollVerdict(d), {"- **FAIL**", "not reproduced for UAV 4",
                               "other UAVs at the bound: 1 (50.0 s, first at t = 100.5 s), 2 (",
                               ", 5 (50.0 s, first at t = 100.5 s)."});
}

TEST(SharpTurnRollVerdict, WithoutUav4TheFiguresUavIsJudgedAndNamed) {
  const RunData d = sharpTurnRun(
      -0.03, [](int, double t) { return inTurn(t) ? -30.0 : 0.0; }, {1, 2, 5});
  expectParts(rollVerdict(d), {"- **PASS**", "the run has no UAV 4, judged on UAV 5, the inputs "
                                             "figure's",
                               "UAV 5's commanded roll is at ±30° for 100 steps",
                               "other UAVs at the bound: 1 (50.0 s, first at t = 100.5 s), 2 ("});
}

TEST(SharpTurnRollVerdict, SlotUnknownToTheScenarioSaysSo) {
  RunData d = sharpTurnRun(-0.03, [](int id, double t) {
    return inTurn(t) && id != 4 ? -30.0 : -20.0;
  });
  d.offsets.erase(4);
  expectParts(rollVerdict(d), {"- **FAIL**", "UAV 4's slot is not in the scenario: the roll it "
                                             "needs cannot be computed"});
}

// A run whose ground station was lost and resumed (skein-ground --resume) says so, per outage.
TEST(GroundOutagesInTheReport, EveryOutageWithItsStepsAndWallTime) {
  RunData d = sharpTurnRun(0.02, [](int, double) { return 0.0; });
  d.summary = nlohmann::json::parse(R"({"ground_outages": [
      {"from_step": 115, "resumed_at_step": 116, "wall_s": 9.61},
      {"from_step": 300, "resumed_at_step": 300, "wall_s": 2.04}]})");
  expectParts(skein::plots::reportMarkdown(d, skein::PlotOptions{}, {}),
              {"| ground station lost | before step 115, resumed at step 116 after 9.6 s; before step 300, "
               "resumed at step 300 after 2.0 s (skein-ground --resume; the wall time is the last ground "
               "station's) |"});
  d.summary = nlohmann::json::object();
  EXPECT_FALSE(has(skein::plots::reportMarkdown(d, skein::PlotOptions{}, {}), "ground station lost"));
}

// Realtime: the rows read back from the agents' history and those lost, per UAV and steps.
TEST(GroundOutagesInTheReport, ARealtimeOutageNamesTheRowsRecoveredAndLost) {
  RunData d = sharpTurnRun(0.02, [](int, double) { return 0.0; });
  d.summary = nlohmann::json::parse(R"({"ground_outages": [
      {"from_step": 40, "resumed_at_step": 127, "wall_s": 5.47, "rows_recovered": 303, "rows_lost": 52,
       "steps_lost": [{"id": 2, "from_step": 40, "to_step": 64}, {"id": 1, "from_step": 40, "to_step": 66}]}]})");
  expectParts(skein::plots::reportMarkdown(d, skein::PlotOptions{}, {}),
              {"before step 40, resumed at step 127 after 5.5 s, 303 rows read back from the agents' history, "
               "52 rows lost (UAV 2 steps 40-64, UAV 1 steps 40-66)"});
}

// After --obstacles-at the report lists every map with its steps, and says what the incursions
// were judged against.
TEST(ObstacleMapsInTheReport, EveryMapWithItsStepsAndSource) {
  RunData d = sharpTurnRun(0.02, [](int, double) { return 0.0; });
  d.summary = nlohmann::json::parse(R"({"obstacle_count": 2, "obstacle_incursions": 0, "obstacle_maps": [
      {"from_step": 0, "to_step": 5, "source": "scenario", "obstacle_count": 2, "obstacles": []},
      {"from_step": 5, "to_step": 5, "source": "a.yaml", "obstacle_count": 1, "obstacles": []},
      {"from_step": 5, "to_step": 400, "source": "empty.yaml", "obstacle_count": 0, "obstacles": []}]})");
  const std::string report = skein::plots::reportMarkdown(d, skein::PlotOptions{}, {});
  expectParts(report, {"| obstacles | 2 (the scenario's map); maps in force: steps 0-4: 2 (scenario); "
                       "replaced at step 5: 1 (a.yaml); steps 5-399: 0 (empty.yaml) |",
                       "Obstacle incursions: 0 rows (each row against the map in force at its step)"});
}

TEST(ObstacleMapsInTheReport, OneMapIsJustTheCount) {
  RunData d = sharpTurnRun(0.02, [](int, double) { return 0.0; });
  d.summary = nlohmann::json::parse(R"({"obstacle_count": 2, "obstacle_maps": [
      {"from_step": 0, "to_step": 400, "source": "scenario", "obstacle_count": 2, "obstacles": []}]})");
  const std::string report = skein::plots::reportMarkdown(d, skein::PlotOptions{}, {});
  expectParts(report, {"| obstacles | 2 |"});
  EXPECT_FALSE(has(report, "map in force"));
}

// A distributed run's outages (UAVs lost and taken up again) are listed with their steps.
TEST(OutagesInTheReport, EveryOutageWithItsSteps) {
  RunData d = sharpTurnRun(0.05, [](int, double) { return 0.0; });
  d.summary = nlohmann::json::parse(R"({"outages": [
      {"id": 3, "lost_at_step": 90, "rejoined_at_step": 138, "steps_missing": 48, "outage_s": 2.3,
       "cause": "lost UAV 3 (pid 7 on vm): not heard from for 3 s, at step 90"},
      {"id": 2, "lost_at_step": 200, "rejoined_at_step": null, "steps_missing": 0, "outage_s": 0, "cause": "lost UAV 2"}]})");
  const std::string report = skein::plots::reportMarkdown(d, skein::PlotOptions{}, {});
  expectParts(report, {"- UAV 3: lost at step 90 (lost UAV 3 (pid 7 on vm): not heard from for 3 s, at step 90), "
                       "back at step 138 after 2.3 s; 48 steps without its row",
                       "- UAV 2: lost at step 200 (lost UAV 2), never back"});
  d.summary = nlohmann::json::object();
  EXPECT_FALSE(has(skein::plots::reportMarkdown(d, skein::PlotOptions{}, {}), "## Outages"));
}

// A realtime run's held slots (a UAV's telemetry lagged: a link fault) with their steps.
TEST(HeldSlotsInTheReport, EverySlotWithItsStepsAndWhetherItsUavCameBack) {
  RunData d = sharpTurnRun(0.05, [](int, double) { return 0.0; });
  d.summary = nlohmann::json::parse(R"({"held_slots": [
      {"id": 3, "from_step": 105, "to_step": 140, "back_at_step": 141},
      {"id": 4, "from_step": 105, "to_step": 399, "back_at_step": null}]})");
  const std::string report = skein::plots::reportMarkdown(d, skein::PlotOptions{}, {});
  expectParts(report, {"- UAV 3: held for its neighbours at steps 105 .. 140, heard again at step 141",
                       "- UAV 4: held for its neighbours at steps 105 .. 399, never heard again"});
  d.summary = nlohmann::json::object();
  EXPECT_FALSE(has(skein::plots::reportMarkdown(d, skein::PlotOptions{}, {}), "## Held slots"));
}
