#include "skein/controller/nmpc.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstring>
#include <limits>

namespace skein {

const char* toString(SolverStatus s) {
  switch (s) {
    case SolverStatus::kConverged: return "converged";
    case SolverStatus::kMaxIterations: return "max_iterations";
    case SolverStatus::kMaxTime: return "max_time";
    case SolverStatus::kRoundoffLimited: return "roundoff_limited";
    case SolverStatus::kFailed: return "failed";
    case SolverStatus::kNonFinite: return "non_finite";
    case SolverStatus::kInfeasible: return "infeasible";
    case SolverStatus::kForcedFallback: return "forced_fallback";
  }
  return "unknown";
}

namespace {
constexpr double kFeasibilityTol = 1e-7;  // on rates, in SI units
constexpr double kConstraintTol = 1e-10;  // SLSQP's feasibility test of c(z) <= 0 (scaled)
}

NmpcSolver::NmpcSolver(const ControllerParams& params, int max_extra_rows)
    : params_(params),
      model_(params.vehicle),
      slsqp_(2 * params.horizon, 4 * params.horizon + max_extra_rows) {
  const int n = 2 * params_.horizon;
  // Decision variables are scaled to O(1): z = u / scale (speed by its half range, roll by its
  // bound), so SLSQP's initial identity Hessian fits both inputs.
  const double speed_scale = 0.5 * (params_.bounds.speed_max_mps - params_.bounds.speed_min_mps);
  const double roll_scale = params_.bounds.roll_max_rad;
  std::array<double, 2 * kMaxHorizon> lb{}, ub{};
  for (int s = 0; s < params_.horizon; ++s) {
    scale_[2 * s] = speed_scale;
    scale_[2 * s + 1] = roll_scale;
    lb[2 * s] = params_.bounds.speed_min_mps / speed_scale;
    ub[2 * s] = params_.bounds.speed_max_mps / speed_scale;
    lb[2 * s + 1] = -1.0;
    ub[2 * s + 1] = 1.0;
  }
  lb_ = lb;
  ub_ = ub;
  tape_.resize(static_cast<size_t>(4 * params_.horizon * std::max(1, params_.solver.model_substeps)));
  // The C API is used so that every outcome is an explicit nlopt_result code (the C++ wrapper
  // of NLopt 2.7 throws on some failures and returns on others).
  opt_ = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
  nlopt_set_lower_bounds(opt_, lb.data());
  nlopt_set_upper_bounds(opt_, ub.data());
  nlopt_set_min_objective(opt_, &NmpcSolver::objective, this);
  std::array<double, 4 * kMaxHorizon> tol{};
  tol.fill(kConstraintTol);
  nlopt_add_inequality_mconstraint(opt_, static_cast<unsigned>(2 * n), &NmpcSolver::rateConstraints,
                                   this, tol.data());
  nlopt_set_maxeval(opt_, params_.solver.max_iterations);
  // The time bound is checked on this thread's CPU time in the objective (see objective()),
  // not by NLopt's wall clock: a process that is paused or preempted in the middle of a solve
  // must reach the same result, or lockstep runs would stop being deterministic.
  nlopt_set_maxtime(opt_, 0.0);
  nlopt_set_ftol_rel(opt_, params_.solver.ftol_rel);
  nlopt_set_xtol_rel(opt_, params_.solver.xtol_rel);
}

NmpcSolver::~NmpcSolver() { nlopt_destroy(opt_); }

#ifndef SKEIN_WITH_IPOPT
double NmpcSolver::solveIpopt(SolveResult& r) {
  r.status = SolverStatus::kFailed;  // validate() rejects the backend in such a build
  return 0.0;
}
#endif

void NmpcSolver::predict(const StateVector& s0, const InputSequence& u,
                         StateSequence& states) const {
  states[0] = s0;
  for (int s = 0; s < params_.horizon; ++s)
    states[s + 1] = model_.step(states[s], u[s], params_.dt_s, params_.solver.model_substeps);
}

double NmpcSolver::scaledCost(const double* z, double* grad) {
  const int N = params_.horizon;
  for (int s = 0; s < N; ++s) {
    u_[s][0] = z[2 * s] * scale_[2 * s];
    u_[s][1] = z[2 * s + 1] * scale_[2 * s + 1];
  }
  const double fs = objective_scale_;
  if (!grad) return fs * cost(*problem_, u_, nullptr);
  if (params_.solver.analytic_gradients) {
    const double J = cost(*problem_, u_, grad);
    for (int i = 0; i < 2 * N; ++i) grad[i] *= fs * scale_[i];  // dJ/dz = dJ/du * scale
    return fs * J;
  }
  // Baseline for benchmarks: central finite differences in the scaled variables.
  const double J = cost(*problem_, u_, nullptr);
  constexpr double h = 1e-6;
  for (int i = 0; i < 2 * N; ++i) {
    InputSequence up = u_, dn = u_;
    up[i / 2][i % 2] += h * scale_[i];
    dn[i / 2][i % 2] -= h * scale_[i];
    grad[i] = fs * (cost(*problem_, up, nullptr) - cost(*problem_, dn, nullptr)) / (2 * h);
  }
  return fs * J;
}

void NmpcSolver::noteHorizonPrediction(const StateVector& s0, const InputSequence& u,
                                       bool recorded) {
  predicted_from_ = s0;
  predicted_inputs_ = u;
  horizon_predicted_ = true;
  horizon_recorded_ = recorded;
}

bool NmpcSolver::horizonPredicted(const StateVector& s0, const InputSequence& u) const {
  const std::size_t inputs = sizeof(InputVector) * static_cast<std::size_t>(params_.horizon);
  return horizon_predicted_ && std::memcmp(s0.data(), predicted_from_.data(), sizeof(StateVector)) == 0 &&
         std::memcmp(u.data(), predicted_inputs_.data(), inputs) == 0;
}

namespace {
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

bool NmpcSolver::timeBoundHit() {
  // The bound is on the thread's CPU time, whose clock is a system call (no vDSO: ~1.7 us on
  // the bench's VM, ~4 % of a solve when read every 4th evaluation). A thread's CPU time never
  // exceeds the wall time since the solve began, so the CPU clock is read only once the wall
  // clock (vDSO, ~30 ns) has passed the bound.
  const double bound_s = params_.solver.max_time_s;
  if (!time_bound_hit_ &&
      std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_wall_start_).count() > bound_s &&
      threadCpuSeconds() - solve_cpu_start_s_ > bound_s)
    time_bound_hit_ = true;
  return time_bound_hit_;
}

double NmpcSolver::objective(unsigned, const double* z, double* grad, void* self_ptr) {
  auto* self = static_cast<NmpcSolver*>(self_ptr);
  if (self->timeBoundHit()) nlopt_force_stop(self->opt_);
  return self->scaledCost(z, grad);
}

double NmpcSolver::slsqpObjective(const double* z, double* grad, void* self_ptr) {
  auto* self = static_cast<NmpcSolver*>(self_ptr);
  if (self->timeBoundHit()) self->slsqp_.forceStop();  // stops after this evaluation
  return self->scaledCost(z, grad);
}

void NmpcSolver::slsqpConstraints(const double* z, double* result, double* jac, void* self_ptr) {
  auto* self = static_cast<NmpcSolver*>(self_ptr);
  self->evaluateRateConstraints(self->problem_->last_command, z, result, jac);
  if (self->extra_ != nullptr && self->extra_->rows() > 0) {
    const int rate_rows = 4 * self->params_.horizon, n = 2 * self->params_.horizon;
    self->extra_->evaluate(z, result + rate_rows, jac ? jac + rate_rows * n : nullptr);
  }
}

void NmpcSolver::rateConstraints(unsigned, double* result, unsigned, const double* z,
                                 double* grad, void* self_ptr) {
  auto* self = static_cast<NmpcSolver*>(self_ptr);
  self->evaluateRateConstraints(self->problem_->last_command, z, result, grad);
}

void NmpcSolver::evaluateRateConstraints(const InputVector& last, const double* z, double* result,
                                         double* grad) const {
  // (3.10) rate limits as 4N linear inequalities c(z) <= 0:
  //   +(z_s - z_{s-1}) - dmax/scale <= 0 and -(z_s - z_{s-1}) - dmax/scale <= 0, z_{-1} = last.
  const ControllerParams& p = params_;
  const unsigned n = static_cast<unsigned>(2 * p.horizon), m = 2 * n;
  const double dmax[2] = {p.speedStepMax(), p.rollStepMax()};
  if (grad) std::fill(grad, grad + m * n, 0.0);
  unsigned row = 0;
  for (int s = 0; s < p.horizon; ++s) {
    for (int i = 0; i < 2; ++i) {
      const int col = 2 * s + i;
      const double sc = scale_[col];
      const double prev = s == 0 ? last[i] / sc : z[col - 2];
      const double diff = z[col] - prev;
      result[row] = diff - dmax[i] / sc;
      result[row + 1] = -diff - dmax[i] / sc;
      if (grad) {
        grad[row * n + col] = 1.0;
        grad[(row + 1) * n + col] = -1.0;
        if (s > 0) {
          grad[row * n + col - 2] = -1.0;
          grad[(row + 1) * n + col - 2] = 1.0;
        }
      }
      row += 2;
    }
  }
}

bool NmpcSolver::feasible(const InputVector& last, const InputSequence& u, double tol) const {
  const auto& b = params_.bounds;
  InputVector prev = last;
  for (int s = 0; s < params_.horizon; ++s) {
    if (!u[s].allFinite()) return false;
    if (u[s][0] < b.speed_min_mps - tol || u[s][0] > b.speed_max_mps + tol) return false;
    if (std::abs(u[s][1]) > b.roll_max_rad + tol) return false;
    if (std::abs(u[s][0] - prev[0]) > params_.speedStepMax() + tol) return false;
    if (std::abs(u[s][1] - prev[1]) > params_.rollStepMax() + tol) return false;
    prev = u[s];
  }
  return true;
}

InputSequence NmpcSolver::project(const InputVector& last, const InputSequence& u) const {
  // Forward clamp: each command into the box and within one rate step of the previous one.
  // Both sets are intervals and the last command lies in the box, so their intersection is
  // never empty and the result is feasible by construction.
  const auto& b = params_.bounds;
  InputSequence out = u;
  InputVector prev = last;
  prev[0] = std::clamp(prev[0], b.speed_min_mps, b.speed_max_mps);
  prev[1] = std::clamp(prev[1], -b.roll_max_rad, b.roll_max_rad);
  for (int s = 0; s < params_.horizon; ++s) {
    InputVector v = out[s].allFinite() ? out[s] : prev;
    const double lo0 = std::max(b.speed_min_mps, prev[0] - params_.speedStepMax());
    const double hi0 = std::min(b.speed_max_mps, prev[0] + params_.speedStepMax());
    const double lo1 = std::max(-b.roll_max_rad, prev[1] - params_.rollStepMax());
    const double hi1 = std::min(b.roll_max_rad, prev[1] + params_.rollStepMax());
    v[0] = std::clamp(v[0], lo0, hi0);
    v[1] = std::clamp(v[1], lo1, hi1);
    out[s] = v;
    prev = v;
  }
  return out;
}

SolveResult NmpcSolver::solve(const NmpcProblem& problem, const InputSequence& guess,
                              NmpcConstraints* extra) {
  const auto t0 = std::chrono::steady_clock::now();
  const int N = params_.horizon;
  problem_ = &problem;
  extra_ = extra;
  SolveResult r;
  const InputSequence start = project(problem.last_command, guess);
  for (int s = 0; s < N; ++s) {
    z_[2 * s] = start[s][0] / scale_[2 * s];
    z_[2 * s + 1] = start[s][1] / scale_[2 * s + 1];
  }
  time_bound_hit_ = false;
  solve_wall_start_ = t0;
  solve_cpu_start_s_ = threadCpuSeconds();
  scaleObjective();
  double f = 0;
  if (params_.solver.backend == SolverBackend::kIpopt) f = solveIpopt(r);
  else if (params_.solver.backend == SolverBackend::kSlsqp) f = solveSlsqp(r);
  else f = solveNlopt(r);
  for (int s = 0; s < N; ++s) {
    r.inputs[s][0] = z_[2 * s] * scale_[2 * s];
    r.inputs[s][1] = z_[2 * s + 1] * scale_[2 * s + 1];
  }

  if (!isFailure(r.status)) {
    bool finite = std::isfinite(f);
    for (int s = 0; s < N; ++s) finite = finite && r.inputs[s].allFinite();
    if (!finite) {
      r.status = SolverStatus::kNonFinite;
    } else if (!feasible(problem.last_command, r.inputs, kFeasibilityTol)) {
      r.status = SolverStatus::kInfeasible;
    } else {
      // Remove round-off at the bounds so that the applied command is strictly inside them.
      r.inputs = project(problem.last_command, r.inputs);
      r.cost = cost(problem, r.inputs, nullptr);
    }
  }
  problem_ = nullptr;
  extra_ = nullptr;
  r.solve_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void NmpcSolver::scaleObjective() {
  // Objective scaling (as IPOPT's gradient-based scaling): SLSQP starts from an identity
  // Hessian, so the gradient at the start is brought to O(1); the optimum does not change.
  objective_scale_ = 1.0;
  double g0[2 * kMaxHorizon];
  scaledCost(z_.data(), g0);
  double gmax = 0;
  for (int i = 0; i < 2 * params_.horizon; ++i) gmax = std::max(gmax, std::abs(g0[i]));
  objective_scale_ = (std::isfinite(gmax) && gmax > 1.0) ? 1.0 / gmax : 1.0;
}

double NmpcSolver::solveSlsqp(SolveResult& r) {
  SlsqpSettings st;
  st.ftol_rel = params_.solver.ftol_rel;
  st.xtol_rel = params_.solver.xtol_rel;
  st.max_evaluations = params_.solver.max_iterations;
  st.constraint_tol = kConstraintTol;
  st.constraints = 4 * params_.horizon + (extra_ != nullptr ? extra_->rows() : 0);
  double f = 0;
  const SlsqpResult code = slsqp_.minimize(&NmpcSolver::slsqpObjective, &NmpcSolver::slsqpConstraints,
                                           this, lb_.data(), ub_.data(), z_.data(), &f, st);
  r.nlopt_result = static_cast<int>(code);
  r.evaluations = slsqp_.evaluations();
  if (code == SlsqpResult::kMaxEvalReached) r.status = SolverStatus::kMaxIterations;
  else if (code == SlsqpResult::kForcedStop && time_bound_hit_) r.status = SolverStatus::kMaxTime;
  else if (code == SlsqpResult::kRoundoffLimited) r.status = SolverStatus::kRoundoffLimited;
  else if (static_cast<int>(code) > 0) r.status = SolverStatus::kConverged;
  else r.status = SolverStatus::kFailed;
  return f;
}

double NmpcSolver::solveNlopt(SolveResult& r) {
  double f = 0;
  const nlopt_result code = nlopt_optimize(opt_, z_.data(), &f);
  r.nlopt_result = static_cast<int>(code);
  r.evaluations = nlopt_get_numevals(opt_);
  if (code == NLOPT_MAXEVAL_REACHED) r.status = SolverStatus::kMaxIterations;
  else if (code == NLOPT_MAXTIME_REACHED || (code == NLOPT_FORCED_STOP && time_bound_hit_))
    r.status = SolverStatus::kMaxTime;  // the point reached so far, if feasible, is flown
  else if (code == NLOPT_ROUNDOFF_LIMITED) r.status = SolverStatus::kRoundoffLimited;
  else if (code > 0) r.status = SolverStatus::kConverged;
  else r.status = SolverStatus::kFailed;
  return f;
}

}  // namespace skein
