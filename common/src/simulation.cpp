#include "skein/simulation.hpp"

namespace skein {

InProcessSimulation::InProcessSimulation(const Scenario& scenario, const DelayModelParams& delay)
    : scenario_(scenario), reference_(scenario.reference), steps_(scenario.steps()) {
  for (const UavSpec& u : scenario_.uavs)
    uavs_.push_back(std::make_unique<UavAgentCore>(u.id, u.offset, u.initial,
                                                   scenario_.controller, DelayModel(delay)));
  records_.reserve(static_cast<std::size_t>(steps_) * uavs_.size());
}

void InProcessSimulation::step() {
  if (done()) return;
  reference_.window(k_, scenario_.horizon, scenario_.dt_s, window_);
  // Every UAV solves step k from plans stamped k-1 or older, as they would in parallel...
  for (auto& uav : uavs_) records_.push_back(uav->step(k_, window_, scenario_.obstacles));
  // ...then the plans of step k reach everybody (each receiver's delay model decides the rest).
  for (auto& sender : uavs_)
    for (auto& receiver : uavs_)
      if (receiver != sender) receiver->receivePlan(sender->plan());
  ++k_;
}

}  // namespace skein
