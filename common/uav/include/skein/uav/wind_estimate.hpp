#pragma once
// Safe mode's estimate of the wind from the UAV's own track (issue 28), as autopilots make one:
// each step, where the UAV measured itself against where its model put it after the command it
// flew, divided by the period, low-passed. The model (2.1) has no wind, so in a steady wind the
// residual is the wind; measurement noise averages out: over the samples so far at first, then
// over the time constant.
#include "skein/model/vehicle.hpp"

namespace skein {

class WindEstimate {
 public:
  static constexpr double kTimeConstant_s = 10;  // ~20 periods: noise of 2 m -> ~1 m/s
  static constexpr double kMax_mps = 60;          // beyond the scenarios' 50 m/s: a bad fix

  // The measured state at step k, after `command` flown from `previous` (measured at k-1) by
  // `model` over dt_s in `substeps` RK4 steps (the plant's own integration: exactly zero
  // without wind, noise or lags that differ from the model's).
  void update(const StateVector& previous, const InputVector& command, const StateVector& measured,
              const VehicleModel& model, double dt_s, int substeps);
  const Position& wind() const { return wind_; }

 private:
  Position wind_ = Position::Zero();
  int samples_ = 0;
};

}  // namespace skein
