#include "skein/eval/simulation.hpp"

#include <utility>

namespace skein {

std::vector<std::unique_ptr<UavAgentCore>> makeUavs(const Scenario& scenario,
                                                    const DelayModelParams& delay) {
  std::vector<std::unique_ptr<UavAgentCore>> uavs;
  std::vector<std::pair<int, VehicleState>> starts;
  for (const UavSpec& u : scenario.uavs) starts.emplace_back(u.id, u.initial);
  // One start plan for all: every UAV would make the same.
  const auto fleet = std::make_shared<FleetStart>(std::move(starts), scenario.controller);
  for (const UavSpec& u : scenario.uavs) {
    uavs.push_back(std::make_unique<UavAgentCore>(u.id, u.offset, u.initial, scenario.controller,
                                                  DelayModel(delay, scenario.controller.dt_s)));
    uavs.back()->setFleetStart(fleet);
    uavs.back()->setDisturbance(scenario.disturbance);
  }
  return uavs;
}

GroupReferences::GroupReferences(const Scenario& scenario)
    : horizon_(scenario.controller.horizon), dt_s_(scenario.dt_s) {
  for (int g = 0; g < scenario.groups(); ++g) references_.emplace_back(scenario.referenceOf(g));
  windows_.resize(references_.size());
}

void GroupReferences::atStep(std::int64_t k) {
  for (std::size_t g = 0; g < references_.size(); ++g) references_[g].window(k, horizon_, dt_s_, windows_[g]);
}

InProcessSimulation::InProcessSimulation(const Scenario& scenario, const DelayModelParams& delay,
                                         std::vector<ObstacleUpdate> obstacle_updates)
    : scenario_(scenario),
      references_(scenario),
      obstacles_(scenario.obstacles, std::move(obstacle_updates)),
      uavs_(makeUavs(scenario, delay)),
      steps_(scenario.steps()) {
  records_.reserve(static_cast<std::size_t>(steps_) * uavs_.size());
}

void InProcessSimulation::step() {
  if (done()) return;
  references_.atStep(k_);
  // Every UAV solves step k from plans stamped k-1 or older, as they would in parallel...
  for (std::size_t i = 0; i < uavs_.size(); ++i)
    records_.push_back(uavs_[i]->step(k_, references_.window(scenario_.uavs[i].group), obstacles_.at(k_)));
  // ...then the plans of step k reach everybody (each receiver's delay model decides the rest);
  // after the last step nobody is left to use them, as in a distributed run.
  ++k_;
  if (done()) return;
  for (auto& sender : uavs_)
    for (auto& receiver : uavs_)
      if (receiver != sender) receiver->receivePlan(sender->plan());
}

}  // namespace skein
