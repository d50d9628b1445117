#pragma once
// Fixed-wing kinematics with first-order autopilot lags, (2.1), and its zero-order-hold
// discretisation (2.5) by fixed-step RK4.
#include "skein/model/types.hpp"

namespace skein {

struct VehicleParams {
  double speed_lag_s = 3.2;  // alpha_v (Table 1)
  double roll_lag_s = 0.6;   // alpha_gamma (Table 1 calls it alpha_r)
  double gravity_mps2 = 9.81;
};

// What the adjoint of one RK4 stage needs from the forward pass: the stage's speed and the
// trigonometric values of its heading and roll (recorded so that the reverse sweep needs no
// sin/cos/tan of its own).
struct StageTape {
  double speed_mps = 0, sin_heading = 0, cos_heading = 0, tan_roll = 0;
};
constexpr int kMaxModelSubsteps = 50;  // the adjoint's stage tape (controller.solver.model_substeps)
// controller.solver.plant_substeps: 200 RK4 steps of a control period integrate (2.1) to
// round-off already; more would only cost time in every agent, at every step.
constexpr int kMaxPlantSubsteps = 200;

struct VehicleState {
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 0, roll_rad = 0;
  StateVector vector() const;
  static VehicleState fromVector(const StateVector& s);
};

class VehicleModel {
 public:
  explicit VehicleModel(const VehicleParams& params = {}) : params_(params) {}

  // Continuous dynamics s_dot = f(s, u), (2.1).
  StateVector derivative(const StateVector& s, const InputVector& u) const;

  // One control period under zero-order hold: `substeps` RK4 steps of dt_s / substeps.
  StateVector step(const StateVector& s, const InputVector& u, double dt_s, int substeps) const;

  // step() that also records its 4 * substeps RK4 stages in tape (same result, bit for bit).
  StateVector stepRecorded(const StateVector& s, const InputVector& u, double dt_s, int substeps,
                           StageTape* tape) const;

  // Reverse mode (discrete adjoint) of step(): given mu_next = dJ/ds+, adds dJ/ds to mu_s and
  // dJ/du to mu_u. Exact for the RK4 map; from the stages recorded by stepRecorded() it is a
  // few sparse vector-Jacobian products, without trigonometry.
  void stepAdjointRecorded(const StageTape* tape, double dt_s, int substeps,
                           const StateVector& mu_next, StateVector& mu_s, InputVector& mu_u) const;
  // The same from s and u (records the stages itself).
  void stepAdjoint(const StateVector& s, const InputVector& u, double dt_s, int substeps,
                   const StateVector& mu_next, StateVector& mu_s, InputVector& mu_u) const;

  // step() that also carries forward the sensitivities of the state to the decision variables
  // (tangent linear RK4): `sens` holds d s / d z_c for `columns` variables (column-major, 5 per
  // column), and du[2c], du[2c + 1] are d u / d z_c of this step's speed and roll commands.
  StateVector stepTangent(const StateVector& s, const InputVector& u, double dt_s, int substeps,
                          double* sens, int columns, const double* du) const;
  // The tangent part of stepTangent() alone, from the stages stepRecorded() recorded of the same
  // step: the same sensitivities bit for bit, without the trigonometry.
  void tangentRecorded(const StageTape* tape, double dt_s, int substeps, double* sens, int columns,
                       const double* du) const;

  const VehicleParams& params() const { return params_; }

 private:
  void tangentOfSubstep(const StageTape* stages, double h, double* sens, int columns,
                        const double* du) const;
  // f(s, u) that records the stage for the adjoint.
  StateVector derivative(const StateVector& s, const InputVector& u, StageTape& stage) const;
  // v^T df/ds and v^T df/du at a recorded stage, from the sparse structure of (2.1).
  void vectorJacobian(const StageTape& stage, const StateVector& v, StateVector& vt_ds,
                      InputVector& vt_du) const;

  VehicleParams params_;
};

}  // namespace skein
