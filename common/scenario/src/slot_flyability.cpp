#include "skein/scenario/slot_flyability.hpp"

#include <cmath>
#include <map>
#include <utility>

#include "skein/model/range.hpp"  // formatNumber
#include "skein/model/reference.hpp"

namespace skein {

std::vector<UnflyableSlot> unflyableSlots(const Scenario& sc) {
  const InputBounds& b = sc.controller.bounds;
  std::vector<UnflyableSlot> out;
  for (const UavSpec& u : sc.uavs) {
    const ReferenceDefinition& ref = sc.referenceOf(u.group);
    for (const TurnSegment& t : ref.turns) {
      ReferencePoint p;  // heading 0: the motion's magnitudes do not depend on it
      p.speed_mps = ref.speed_mps;
      p.turn_rate_radps = t.rate_radps;
      const SlotMotion m = slotMotion(p, u.offset, sc.controller.vehicle.gravity_mps2);
      if (m.speed_mps < b.speed_min_mps || m.speed_mps > b.speed_max_mps ||
          std::abs(m.roll_rad) > b.roll_max_rad)
        out.push_back({u.id, u.group, t, m.speed_mps, m.roll_rad});
    }
  }
  return out;
}

std::vector<std::string> describeUnflyableSlots(const Scenario& sc,
                                                const std::vector<UnflyableSlot>& slots) {
  // Per group and turn: how many, and the one furthest outside the speed bounds.
  std::map<std::pair<int, double>, std::vector<const UnflyableSlot*>> by_turn;
  for (const UnflyableSlot& s : slots) by_turn[{s.group, s.turn.from_s}].push_back(&s);
  const InputBounds& b = sc.controller.bounds;
  auto outside = [&](const UnflyableSlot& s) {
    return std::max(s.speed_mps - b.speed_max_mps, b.speed_min_mps - s.speed_mps);
  };
  std::vector<std::string> out;
  for (const auto& [key, list] : by_turn) {
    const UnflyableSlot* worst = list.front();
    for (const UnflyableSlot* s : list)
      if (outside(*s) > outside(*worst)) worst = s;
    const TurnSegment& t = worst->turn;
    out.push_back(sc.source_file + ": formation not possible in the turn (" + formatNumber(t.from_s) +
                  ", " + formatNumber(t.to_s) + "] s at " + formatNumber(t.rate_radps) + " rad/s" +
                  (key.first != 0 ? " of group " + std::to_string(key.first) : std::string()) + ": " +
                  std::to_string(list.size()) + " slot(s) outside the bounds (speed [" +
                  formatNumber(b.speed_min_mps) + ", " + formatNumber(b.speed_max_mps) +
                  "] m/s, roll up to " + formatNumber(radToDeg(b.roll_max_rad)) + " deg); UAV " +
                  std::to_string(worst->uav_id) + "'s needs " + formatNumber(std::round(worst->speed_mps)) +
                  " m/s and " + formatNumber(std::round(radToDeg(worst->roll_rad) * 10) / 10) + " deg");
  }
  return out;
}

}  // namespace skein
