#pragma once
// Everything one UAV runs, shared verbatim by the in-process simulator and the DDS agent:
// its simulated vehicle, its controller, the plans it holds from neighbours and the delay model
// that decides which of them it may use. Inputs arrive as arguments; nothing here does IO.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "skein/controller/controller.hpp"
#include "skein/controller/neighbour.hpp"
#include "skein/model/vehicle.hpp"
#include "skein/safety/start_manoeuvre.hpp"
#include "skein/uav/disturbed_plant.hpp"
#include "skein/uav/wind_estimate.hpp"

namespace skein {

// Where a neighbour's plan in use put it at this step (its aligned point s = 0, (3.8)): the
// communication metrics compare it with where the neighbour really was.
struct NeighbourPrediction {
  int id = 0;
  Position position = Position::Zero();
};

// One row of log.csv: what UAV `id` saw and did at step k (state at t_k, command over [t_k, t_k+1)).
struct StepRecord {
  std::int64_t step = 0;
  double t_s = 0;
  int id = 0;
  VehicleState state;
  InputVector command = InputVector::Zero();
  Position desired_position = Position::Zero();
  double desired_heading_rad = 0;
  double distance_error_m = 0;
  int priority_rank = 1;
  bool obstacle_active = false;
  std::vector<int> avoiding_ids;
  // Age of every usable neighbour plan at this step (stamp <= k-1-d, not expired), in range of
  // the interaction filter or not, in ascending sender id.
  std::vector<int> plan_ages_steps;
  int neighbours_known = 0;       // usable neighbour plans at this step (= plan_ages_steps.size())
  int neighbours_considered = 0;  // of those, in interaction range: aligned and handed to the NMPC
  std::vector<NeighbourPrediction> predictions;  // of each of those, ascending id
  double solve_us = 0;
  int iterations = 0;
  SolverStatus solver_status = SolverStatus::kConverged;
  bool fallback_used = false;
  double cost = 0;
  // Safe mode (0 / false in paper mode): hard rows in the problem, the flown plan's largest
  // violation of one (metres, 0: none), and whether the committed plan was flown instead of a
  // new plan that violated more.
  int safety_rows = 0;
  double safety_violation_m = 0;
  bool safety_fallback = false;
};

enum class PlanReceipt { kAccepted, kOwn, kInvalid, kDropped };

struct UavCounters {
  int solver_failures = 0;
  int safety_fallbacks = 0;  // safe mode: committed plan flown since the new one violated more
  int invalid_plans = 0;  // non-finite or out-of-range samples, dropped
  int dropped_plans = 0;  // lost by the emulated communication model
  std::int64_t neighbours_known = 0;       // sums over the steps of StepRecord's counts
  std::int64_t neighbours_considered = 0;
};

// The fleet's start manoeuvres (start_manoeuvre.hpp): its initial states (the mission's, every
// UAV's) in ascending id, planned once per map. The cores of one process (skein-sim) share one,
// so the plan is made once rather than once per UAV; each agent has its own, and plans the same
// from the same data.
class FleetStart {
 public:
  FleetStart(std::vector<std::pair<int, VehicleState>> starts, const ControllerParams& params);
  const std::vector<std::pair<int, VehicleState>>& starts() const { return starts_; }
  // The plan for the map of step 0 (made on the first call with that map).
  const StartManoeuvres& plan(const std::vector<Obstacle>& map);

 private:
  std::vector<std::pair<int, VehicleState>> starts_;
  ControllerParams params_;
  bool planned_ = false;
  std::vector<Obstacle> map_;  // the map the plan was made with
  StartManoeuvres plan_;
};

class UavAgentCore {
 public:
  UavAgentCore(int id, FormationOffset slot, const VehicleState& initial,
               const ControllerParams& params, const DelayModel& delay);

  // A neighbour's plan arrives. Invalid ones are counted and never used; `why` says what was wrong.
  PlanReceipt receivePlan(const NeighbourPlan& plan, std::string* why = nullptr);

  // One control period: pick each neighbour's plan by the delay model (stamp <= k-1-d), keep
  // those in interaction range (mayInteract with 2 d_D; O(1) per neighbour, before alignment),
  // solve, and apply the first input to the simulated vehicle for dt_s.
  const StepRecord& step(std::int64_t k, const std::vector<ReferencePoint>& window,
                         const std::vector<Obstacle>& obstacles);

  // A restarted agent takes the UAV up at step k from its last record (step j < k) and the plan
  // made with it, as the ground station held them. k = j + 1: the vehicle flies the record's
  // command on from its state to t_k, exactly where the lost agent's vehicle was; later (realtime:
  // steps went by without it), the state on the held trajectory (held_plan.hpp), within the
  // bounds. The controller starts afresh from that speed and roll; nothing else of the lost
  // agent is known (its neighbours' plans, its warm start).
  void resume(const StepRecord& last, const NeighbourPlan& last_plan, std::int64_t k);

  // What the simulated vehicle meets that the model does not (default: nothing, the paper's
  // perfect plant). Set before the first step.
  void setDisturbance(const DisturbanceParams& d);

  // The fleet whose start manoeuvres this UAV takes at step 0, with the map of that step.
  void setFleetStart(std::shared_ptr<FleetStart> fleet) { fleet_ = std::move(fleet); }
  bool startManoeuvre() const { return start_manoeuvre_; }  // flying one from step 0

  const NeighbourPlan& plan() const { return plan_; }  // published after step()
  VehicleState state() const { return VehicleState::fromVector(state_); }
  const UavCounters& counters() const { return counters_; }
  int id() const { return id_; }
  FormationController& controller() { return *controller_; }

  // The interaction-range filter (default on). It is conservative: a neighbour it leaves out
  // could not have entered the NMPC problem, so runs are bitwise identical with it off, which
  // only costs the alignment of every neighbour's plan (tests and benchmarks compare the two).
  void setInteractionFilter(bool on) { filter_ = on; }
  bool interactionFilter() const { return filter_; }

 private:
  // step's parts: the neighbours' plans usable at k (views_, out_of_range_), the step's record,
  // and the plan this UAV publishes for k.
  void gatherNeighbours(std::int64_t k);
  const StoredPlan* usablePlan(int sender, std::int64_t k) const;  // by the communication model
  // v.aligned (and safe mode's own_aligned) of `plan` at step k, shifted by the wind's drift.
  void alignView(NeighbourView& v, const NeighbourPlan& plan, std::int64_t k, const Position& drift_per_step);
  void record(std::int64_t k, const ControlOutput& out);
  void publish(std::int64_t k, const ControlOutput& out);

  int id_;
  ControllerParams params_;
  DelayModel delay_;
  DisturbedPlant plant_;
  StateVector state_;     // the truth (what log.csv and the metrics hold)
  StateVector measured_;  // what the UAV measures of itself at this step (its controller's)
  // Safe mode's wind estimate, from the last step's measured state and command.
  WindEstimate wind_;
  VehicleModel navigation_;  // the controller's model, as the estimate predicts with it
  bool have_last_ = false;
  StateVector last_measured_ = StateVector::Zero();
  InputVector last_command_ = InputVector::Zero();
  // The obstacles as the controller sees them in the air mass (wind estimate != 0): moving
  // with -wind relative to the UAV's model, which has no wind.
  std::vector<Obstacle> air_obstacles_;
  const std::vector<Obstacle>& obstaclesInAirMass(std::int64_t k, const std::vector<Obstacle>& obstacles);
  std::unique_ptr<FormationController> controller_;  // SafeFormationController in safe mode
  NeighbourPlanStore store_;
  // This UAV's measured positions at its last steps, for the range a plan crossed (range loss).
  struct OwnFix {
    std::int64_t step = -1;
    Position position = Position::Zero();
  };
  std::array<OwnFix, kMaxDelaySteps + 4> own_fixes_{};  // by step modulo its size
  std::int64_t newest_fix_ = -1;
  double rangeAtStamp(const NeighbourPlan& plan) const;
  NeighbourPlanStore own_plans_;  // safe mode: this UAV's own recent plans, by stamp
  double interaction_range_m_ = 0;
  std::vector<NeighbourView> views_;
  std::vector<PriorityKey> out_of_range_;
  bool filter_ = true;
  std::shared_ptr<FleetStart> fleet_;
  bool start_manoeuvre_ = false;
  void takeStartManoeuvre(const std::vector<Obstacle>& obstacles);
  NeighbourPlan plan_;
  StepRecord record_;
  UavCounters counters_;
};

}  // namespace skein
