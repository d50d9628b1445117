#pragma once
// A lost UAV's slot, held while no agent flies it (realtime rejoin): its last plan, made at step
// j with points p(j + s), s = 0..L, and beyond its end continued at the turn rate and speed of its
// last two segments (a constant turn, as a UAV holding its last command flies). The ground station
// publishes heldPlan(last, k) as UAV j's plan of step k, flagged as held, so that its neighbours
// keep avoiding where it would be; the agent restarted for it takes the UAV up from heldState at
// the step it resumes, so that it reappears where the neighbours expected it.
#include <cstdint>

#include "skein/controller/neighbour.hpp"
#include "skein/model/vehicle.hpp"

namespace skein {

// The held position at step k >= last.step.
Position heldPosition(const NeighbourPlan& last, std::int64_t k);
// The held plan stamped k: points k..k + last.plan_length.
NeighbourPlan heldPlan(const NeighbourPlan& last, std::int64_t k);
// The state on the held trajectory at step k: its position, the heading and speed of its next
// segment, and the roll of a coordinated turn at its turn rate (g tan(roll) / v = turn rate).
VehicleState heldState(const NeighbourPlan& last, std::int64_t k, double dt_s, double gravity_mps2);
// A plan made from a state alone, for a UAV whose agent's plans are all gone (a --spawn run
// resumed from log.csv, whose agents died with their ground station): `state` at step `step`
// flown on under `command` held, points p(step + s), s = 0..plan_length.
NeighbourPlan planFromState(int id, std::int64_t step, const VehicleState& state, const InputVector& command,
                            const VehicleModel& model, double dt_s, int substeps, int plan_length);

}  // namespace skein
