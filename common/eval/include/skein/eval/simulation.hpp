#pragma once
// The in-process simulator: every UAV its own UavAgentCore, plans exchanged only through each
// receiver's delay model, exactly as the distributed system does it, in lockstep.
#include <functional>
#include <memory>
#include <vector>

#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/uav/uav.hpp"

namespace skein {

// The UAVs of a scenario, each with its controller, vehicle and delay model, as the in-process
// run flies them (the benchmark and the allocation tests fly them step by step themselves).
std::vector<std::unique_ptr<UavAgentCore>> makeUavs(const Scenario& scenario,
                                                    const DelayModelParams& delay);

// Every formation group's reference and its window at one step, as a UAV of that group is
// given it (skein-sim, and the benchmark that flies the same runs step by step).
class GroupReferences {
 public:
  explicit GroupReferences(const Scenario& scenario);
  void atStep(std::int64_t k);  // each group's window of steps k..k+N
  const std::vector<ReferencePoint>& window(int group) const {
    return windows_[static_cast<std::size_t>(group)];
  }
  const ReferenceTrajectory& reference(int group) const { return references_[static_cast<std::size_t>(group)]; }

 private:
  std::vector<ReferenceTrajectory> references_;
  std::vector<std::vector<ReferencePoint>> windows_;
  int horizon_ = 0;
  double dt_s_ = 0;
};

class InProcessSimulation {
 public:
  // `obstacle_updates`: maps replacing the scenario's from their step on (--obstacles-at), flown
  // from exactly that step, as a lockstep distributed run does.
  InProcessSimulation(const Scenario& scenario, const DelayModelParams& delay,
                      std::vector<ObstacleUpdate> obstacle_updates = {});
  bool done() const { return k_ >= steps_; }
  std::int64_t currentStep() const { return k_; }
  int steps() const { return steps_; }
  // Advances every UAV by one period and delivers their plans to each other.
  void step();
  const std::vector<StepRecord>& records() const { return records_; }
  const std::vector<std::unique_ptr<UavAgentCore>>& uavs() const { return uavs_; }

 private:
  Scenario scenario_;
  GroupReferences references_;
  ObstacleSchedule obstacles_;
  std::vector<std::unique_ptr<UavAgentCore>> uavs_;
  std::vector<StepRecord> records_;
  std::int64_t k_ = 0;
  int steps_ = 0;
};

}  // namespace skein
