// Formations a scenario flies: each group about its own reference (random starts drawn and
// assigned per group), and the slots no UAV can hold through a reference turn within the bounds
// (slot_flyability.hpp), which the loader names.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "skein/scenario/slot_flyability.hpp"
#include "support/expect_contains.hpp"
#include "support/scenario_fixture.hpp"

namespace skein::test {
namespace {

using FormationGroups = ScenarioTest;

// Group 1 (UAV 3) flies west from group 0's start, so the two boxes overlap: its start is drawn
// in the box about its own reference start, behind it (east), heading west, and never swapped
// with a group-0 state (which would head east), even where a swap would bring both nearer.
TEST_F(FormationGroups, RandomStartsAreDrawnInEachGroupsBoxAndAssignedWithinIt) {
  std::string text = with("uavs:\n", "groups:\n  - reference: {x_m: 3000, y_m: 4000, heading_deg: 270, "
                                     "speed_mps: 150}\nuavs:\n");
  text = with(text, "  - id: 3\n    offset_m: [250, 144]\n", "  - id: 3\n    group: 1\n    offset_m: [0, 577]\n");
  text = with(text, "obstacles:\n  - {x_m: 5000, y_m: 6000, radius_m: 1000}\n  - {x_m: 3000, y_m: 2000, radius_m: 500}\n",
              "");
  const Scenario sc = parseScenario(text, "groups.yaml");
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    const std::vector<VehicleState> s = drawInitialStates(sc, seed);
    ASSERT_EQ(s.size(), 3u);
    // random_init's default box: 3000 m behind to 500 m ahead, 2500 m to each side.
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(s[i].x_m, 3000 - 3000 - 1e-6);
      EXPECT_LE(s[i].x_m, 3000 + 500 + 1e-6);
      EXPECT_NEAR(s[i].heading_rad, kPi / 2, degToRad(30) + 1e-9);
    }
    EXPECT_GE(s[2].x_m, 3000 - 500 - 1e-6);  // group 1 heads west: behind it is east
    EXPECT_LE(s[2].x_m, 3000 + 3000 + 1e-6);
    EXPECT_NEAR(s[2].heading_rad, 3 * kPi / 2, degToRad(30) + 1e-9);
  }
}

// paper_arrow's slots hold in its 0.02 rad/s turn; a V of 100's wing tip 3250 m out does not
// (hypot(150 +- 0.02 * 3250, 0.02 * 1876): 218 m/s on the outside, 93 m/s on the inside).
TEST_F(FormationGroups, SlotsOutsideTheBoundsInATurnAreNamed) {
  const Scenario arrow = loadScenario(kPaperArrow);
  EXPECT_TRUE(unflyableSlots(arrow).empty());
  EXPECT_TRUE(arrow.formation_warnings.empty());

  Scenario wide = arrow;
  wide.uavs[3].offset = {-3250, -1876};
  wide.uavs[4].offset = {3250, -1876};
  const std::vector<UnflyableSlot> slots = unflyableSlots(wide);
  ASSERT_EQ(slots.size(), 2u);
  EXPECT_EQ(slots[0].uav_id, 4);
  EXPECT_NEAR(slots[0].speed_mps, std::hypot(150 + 0.02 * 3250, 0.02 * 1876), 1e-9);
  EXPECT_EQ(slots[1].uav_id, 5);
  EXPECT_NEAR(slots[1].speed_mps, std::hypot(150 - 0.02 * 3250, 0.02 * 1876), 1e-9);
  EXPECT_DOUBLE_EQ(slots[0].turn.from_s, 100);
  const std::vector<std::string> w = describeUnflyableSlots(wide, slots);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_CONTAINS(w[0], "formation not possible in the turn (100, 175] s at 0.02 rad/s: 2 slot(s)");
  EXPECT_CONTAINS(w[0], "UAV 4's needs 218 m/s and 24 deg");

  // The roll bound counts too: in a turn four times as tight every arrow slot needs ~50 deg.
  Scenario tight = arrow;
  tight.reference.turns[0].rate_radps = 0.08;
  EXPECT_EQ(unflyableSlots(tight).size(), arrow.uavs.size());
}

}  // namespace
}  // namespace skein::test
