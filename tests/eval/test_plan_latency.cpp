// Latency beyond whole steps, in the fleet: every neighbour plan a UAV uses has the age the
// communication model gives it (1.2 s at 0.5 s steps: 3 steps), and what it predicted of the
// neighbour is that plan aligned and extrapolated by that age (3.8), exactly.
#include <gtest/gtest.h>

#include <map>
#include <utility>

#include "skein/eval/simulation.hpp"
#include "skein/scenario/scenario.hpp"

namespace skein {
namespace {

TEST(PlanLatencyTest, APlanIsUsedAtTheAgeItHasAndExtrapolatedByThatAge) {
  Scenario sc = loadScenario(std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/paper_arrow.yaml");
  sc.delay = DelayModelParams{};
  sc.delay.latency_ms = 1200;  // arrives 1.2 s after its step: usable 3 steps later
  InProcessSimulation sim(sc, sc.delay);
  std::map<std::pair<int, std::int64_t>, NeighbourPlan> published;  // (id, stamp)
  int checked = 0;
  while (!sim.done()) {
    const std::int64_t k = sim.currentStep();
    const std::size_t before = sim.records().size();
    sim.step();
    for (const auto& uav : sim.uavs()) published[{uav->id(), k}] = uav->plan();
    for (std::size_t i = before; i < sim.records().size(); ++i) {
      const StepRecord& r = sim.records()[i];
      if (k < 3) continue;  // the start manoeuvres' plans (stamp -1) are no one's message
      for (int age : r.plan_ages_steps) ASSERT_EQ(age, 3) << "step " << k << ", UAV " << r.id;
      for (const NeighbourPrediction& p : r.predictions) {
        const NeighbourPlan& used = published.at({p.id, k - 3});
        const Position expected = alignPlan(used, k, sc.controller.planLength())[0];
        ASSERT_EQ(p.position, expected) << "step " << k << ", UAV " << r.id << " of " << p.id;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

}  // namespace
}  // namespace skein
