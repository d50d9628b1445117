// The interaction-range filter is conservative: every logged figure (state, command, desired
// state, errors, rank, obstacle mode, ids avoided, plan ages, evaluations, status, cost) is
// bitwise the same with it on and off; only the solve time and the neighbours considered differ.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "skein/scenario/scenario.hpp"
#include "skein/eval/simulation.hpp"
#include "support/generator_fixture.hpp"

using namespace skein;
using skein::test::basePath;
using skein::test::gen;

namespace {
struct FilterRun {
  std::vector<StepRecord> records;
  std::int64_t known = 0, considered = 0;
};
FilterRun runWithFilter(const Scenario& sc, bool filter) {
  InProcessSimulation sim(sc, sc.delay);
  for (const auto& uav : sim.uavs()) uav->setInteractionFilter(filter);
  while (!sim.done()) sim.step();
  FilterRun r;
  r.records = sim.records();
  for (const auto& uav : sim.uavs()) {
    r.known += uav->counters().neighbours_known;
    r.considered += uav->counters().neighbours_considered;
  }
  return r;
}
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
void expectBitwiseEqual(const Scenario& sc) {
  const FilterRun on = runWithFilter(sc, true), off = runWithFilter(sc, false);
  ASSERT_EQ(on.records.size(), off.records.size());
  for (std::size_t i = 0; i < on.records.size(); ++i) {
    const StepRecord& a = on.records[i];
    const StepRecord& b = off.records[i];
    SCOPED_TRACE("step " + std::to_string(a.step) + " UAV " + std::to_string(a.id));
    ASSERT_EQ(a.step, b.step);
    ASSERT_EQ(a.id, b.id);
    ASSERT_TRUE(same(a.state.x_m, b.state.x_m) && same(a.state.y_m, b.state.y_m) &&
                same(a.state.heading_rad, b.state.heading_rad) &&
                same(a.state.speed_mps, b.state.speed_mps) && same(a.state.roll_rad, b.state.roll_rad));
    ASSERT_TRUE(same(a.command[0], b.command[0]) && same(a.command[1], b.command[1]));
    ASSERT_TRUE(same(a.desired_position.x(), b.desired_position.x()) &&
                same(a.desired_position.y(), b.desired_position.y()) &&
                same(a.desired_heading_rad, b.desired_heading_rad));
    ASSERT_TRUE(same(a.distance_error_m, b.distance_error_m));
    ASSERT_TRUE(same(a.cost, b.cost));
    ASSERT_EQ(a.priority_rank, b.priority_rank);
    ASSERT_EQ(a.obstacle_active, b.obstacle_active);
    ASSERT_EQ(a.avoiding_ids, b.avoiding_ids);
    ASSERT_EQ(a.plan_ages_steps, b.plan_ages_steps);
    ASSERT_EQ(a.iterations, b.iterations);
    ASSERT_EQ(a.solver_status, b.solver_status);
    ASSERT_EQ(a.fallback_used, b.fallback_used);
    ASSERT_EQ(a.neighbours_known, b.neighbours_known);
    ASSERT_EQ(b.neighbours_considered, b.neighbours_known);  // off: every neighbour aligned
    ASSERT_LE(a.neighbours_considered, a.neighbours_known);
  }
  EXPECT_EQ(on.known, off.known);
  EXPECT_EQ(off.considered, off.known);
  EXPECT_LT(on.considered, off.considered) << "the filter must leave some neighbour out";
}
}  // namespace

TEST(InteractionFilter, PaperArrowIsBitwiseTheSameWithAndWithoutIt) {
  // Paper mode: with 5 UAVs safe mode's wider range (the planes' reach over the look-ahead)
  // keeps every neighbour; the generated N = 20 below is in safe mode.
  Scenario sc = loadScenario(basePath());
  sc.controller.avoidance = AvoidanceMode::kPaper;
  expectBitwiseEqual(sc);
}

TEST(InteractionFilter, GeneratedTwentyIsBitwiseTheSameWithAndWithoutIt) {
  expectBitwiseEqual(gen(20, FormationLayout::kV, 1).scenario);
}
