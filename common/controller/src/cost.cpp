// NmpcSolver::cost: the objective J_N + L_o + L_p of (3.9), term by term: the tracking cost J_N
// of (3.2) here, the obstacle penalty L_o (3.3, obstacle_penalty.cpp) and the inter-UAV penalty
// L_p (3.6, inter_uav_penalty.cpp) added at each step, then the gradient by the adjoint sweep.
#include "skein/controller/inter_uav_penalty.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/controller/obstacle_penalty.hpp"

namespace skein {

namespace {
// The state term of (3.2) at one step: x_e of (2.6) over [x, y, psi, v] (gamma carries no error
// term, docs/paper.md), weighted by Q (Q_N at s = N); g receives its derivative in the state.
void addTrackingStage(const StateVector& x, const DesiredState& d, double qp, double qh,
                      double qv, double& J, StateVector& g) {
  const double ex = x[kX] - d.x_m, ey = x[kY] - d.y_m;
  const double eh = wrapAngle(x[kHeading] - d.heading_rad), ev = x[kSpeed] - d.speed_mps;
  J += qp * (ex * ex + ey * ey) + qh * eh * eh + qv * ev * ev;  // (3.2)
  g.setZero();
  g[kX] = 2 * qp * ex;
  g[kY] = 2 * qp * ey;
  g[kHeading] = 2 * qh * eh;
  g[kSpeed] = 2 * qv * ev;
}
}  // namespace

double NmpcSolver::cost(const NmpcProblem& pb, const InputSequence& u, double* grad) {
  const int N = params_.horizon;
  const auto& w = params_.weights;
  const int substeps = params_.solver.model_substeps;
  const int stages = 4 * substeps;
  if (grad) {  // record the RK4 stages for the adjoint sweep
    states_[0] = pb.state;
    for (int s = 0; s < N; ++s)
      states_[s + 1] = model_.stepRecorded(states_[s], u[s], params_.dt_s, substeps, &tape_[s * stages]);
  } else {
    predict(pb.state, u, states_);
  }
  noteHorizonPrediction(pb.state, u, grad != nullptr);

  double J = 0;
  for (int s = 1; s <= N; ++s) {
    const StateVector& x = states_[s];
    const bool terminal = (s == N);
    StateVector& g = dcost_ds_[s];
    addTrackingStage(x, pb.desired[s], terminal ? w.qn_position : w.q_position,
                     terminal ? w.qn_heading : w.q_heading, terminal ? w.qn_speed : w.q_speed,
                     J, g);
    const Position p(x[kX], x[kY]);
    const double t_s = static_cast<double>(pb.step + s) * params_.dt_s;  // time of k+s
    addObstaclePenalty(p, t_s, pb.obstacles.data(), pb.num_obstacles, params_.obstacle, J, g);
    addInterUavPenalty(p, s, pb.avoided.data(), pb.num_avoided, params_.inter_uav, J, g);
  }
  // (3.2): P weighs u(k) .. u(k+N-2); u(k+N-1) enters through x(k+N) and Q_N alone, unless the
  // problem weighs it too (NmpcProblem::weigh_last_input).
  const int penalised_inputs = pb.weigh_last_input ? N : N - 1;
  for (int s = 0; s < penalised_inputs; ++s) {
    const InputVector e = u[s] - pb.desired_input[s];
    J += w.p_speed * e[0] * e[0] + w.p_roll * e[1] * e[1];
  }
  if (grad) costGradient(pb, u, penalised_inputs, grad);
  return J;
}

void NmpcSolver::costGradient(const NmpcProblem& pb, const InputSequence& u,
                              int penalised_inputs, double* grad) {
  // Adjoint sweep: mu_s = dJ/ds_s = dl_s/ds_s + (ds_{s+1}/ds_s)^T mu_{s+1} and
  // dJ/du_s = dl/du_s + (ds_{s+1}/du_s)^T mu_{s+1}, through the RK4 stages (discrete adjoint).
  const int N = params_.horizon;
  const auto& w = params_.weights;
  const int substeps = params_.solver.model_substeps;
  const int stages = 4 * substeps;
  StateVector mu = dcost_ds_[N];
  for (int s = N - 1; s >= 0; --s) {
    const InputVector e = u[s] - pb.desired_input[s];
    StateVector mu_prev = s > 0 ? dcost_ds_[s] : StateVector::Zero();
    InputVector gu = InputVector::Zero();
    model_.stepAdjointRecorded(&tape_[s * stages], params_.dt_s, substeps, mu, mu_prev, gu);
    const double penalised = s < penalised_inputs ? 1.0 : 0.0;
    grad[2 * s] = penalised * 2 * w.p_speed * e[0] + gu[0];
    grad[2 * s + 1] = penalised * 2 * w.p_roll * e[1] + gu[1];
    mu = mu_prev;
  }
}

}  // namespace skein
