#pragma once
// Which slots a UAV cannot hold through its group's reference turns within the controller's
// bounds: in a steady turn at w_r the slot moves at |(v_r - w_r x) f + w_r y r| and needs the
// coordinated-turn roll atan(v w_r / g) (slotMotion, reference.hpp). A slot outside the speed
// bounds, or beyond the roll bound, cannot be held there: formation is not possible in that
// turn, whatever the controller (a big V's wing tips in paper_arrow's turn). Pure.
#include <string>
#include <vector>

#include "skein/scenario/scenario_spec.hpp"

namespace skein {

struct UnflyableSlot {
  int uav_id = 0, group = 0;
  TurnSegment turn;       // of the group's reference
  double speed_mps = 0;   // the slot's in the steady turn
  double roll_rad = 0;    // the coordinated-turn roll it needs
};

// Every (slot, turn) pair the bounds cannot hold, in the order of the UAVs, then the turns.
std::vector<UnflyableSlot> unflyableSlots(const Scenario& sc);

// The loader's warning for `slots` (one sentence per group and turn, naming the file, the turn,
// how many slots and the worst), or none.
std::vector<std::string> describeUnflyableSlots(const Scenario& sc, const std::vector<UnflyableSlot>& slots);

}  // namespace skein
