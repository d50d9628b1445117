#include "skein/uav/wind_estimate.hpp"

#include <algorithm>

namespace skein {

void WindEstimate::update(const StateVector& previous, const InputVector& command,
                          const StateVector& measured, const VehicleModel& model, double dt_s,
                          int substeps) {
  const StateVector predicted = model.step(previous, command, dt_s, substeps);
  const Position residual = (measured.head<2>() - predicted.head<2>()) / dt_s;
  if (residual.x() == 0 && residual.y() == 0 && wind_.isZero()) return;  // no wind: exactly 0
  if (!residual.allFinite()) return;
  // The mean of the residuals so far, then their exponential average: the wind is known within
  // a few steps of the start, not kTimeConstant_s later.
  ++samples_;
  const double a = std::max(std::min(1.0, dt_s / kTimeConstant_s), 1.0 / samples_);
  wind_ += a * (residual - wind_);
  const double n = wind_.norm();
  if (n > kMax_mps) wind_ *= kMax_mps / n;
}

}  // namespace skein
