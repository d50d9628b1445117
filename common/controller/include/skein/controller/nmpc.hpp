#pragma once
// The NMPC of (3.9)-(3.10): minimise J_N + L_o + L_p over u(k..k+N-1) with SLSQP (NLopt's
// algorithm, common/controller/src/slsqp.cpp), analytic gradients (adjoint of the RK4 map), box bounds and
// linear rate-limit constraints. All memory is sized at construction (acados style): solve()
// neither allocates (default backend) nor throws.
#include <array>
#include <chrono>
#include <cstdint>
#include <vector>

#include "skein/model/obstacle.hpp"
#include "skein/controller/params.hpp"
#include "skein/controller/slsqp.hpp"
#include "skein/model/types.hpp"
#include "skein/model/vehicle.hpp"

struct nlopt_opt_s;

namespace skein {

constexpr int kMaxActiveObstacles = 32;
constexpr int kMaxAvoidedNeighbours = 32;

using InputSequence = std::array<InputVector, kMaxHorizon>;
using StateSequence = std::array<StateVector, kMaxHorizon + 1>;

struct DesiredState {  // x^d of (2.6): [x^d, y^d, psi_r, v_r]
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 0;
};

struct NmpcProblem {
  StateVector state = StateVector::Zero();         // s(k)
  InputVector last_command = InputVector::Zero();  // u applied at k-1 (rate limits hold against it)
  std::array<DesiredState, kMaxHorizon + 1> desired{};  // s = 0..N
  std::array<InputVector, kMaxHorizon> desired_input{};  // u^d, s = 0..N-1
  std::int64_t step = 0;  // k: a moving obstacle's centre at k+s is centreAt((k+s) dt)
  int num_obstacles = 0;  // obstacles whose penalty is active at k (held over the horizon)
  std::array<Obstacle, kMaxActiveObstacles> obstacles{};
  int num_avoided = 0;  // higher-priority neighbours inside 2 d_D, aligned to k..k+N
  std::array<PositionTrajectory, kMaxAvoidedNeighbours> avoided{};
  // (3.2) weighs u(k+N-1) only through x(k+N); true: also by P (safe mode holds it beyond N).
  bool weigh_last_input = false;
};

// Inequality constraints c(z) <= 0 added to the problem (3.9)-(3.10) beside the rate limits,
// in the solver's scaled variables z = u / scale (safe mode's hard rows, common/safety).
class NmpcConstraints {
 public:
  virtual ~NmpcConstraints() = default;
  virtual int rows() const = 0;  // at most the solver's max_extra_rows
  // c(z) into result[rows()], and the Jacobian (row-major, rows() x 2N) when jac != nullptr.
  virtual void evaluate(const double* z, double* result, double* jac) = 0;
};

enum class SolverStatus : int {
  kConverged = 0,       // SLSQP success (ftol/xtol)
  kMaxIterations = 1,   // evaluation bound hit, feasible point used
  kMaxTime = 2,         // time bound hit, feasible point used
  kRoundoffLimited = 3, // NLopt roundoff-limited with a feasible point: used
  kFailed = 4,          // NLopt failure code: fallback flown
  kNonFinite = 5,       // non-finite point or cost: fallback flown
  kInfeasible = 6,      // point violates bounds or rate limits: fallback flown
  kForcedFallback = 7,  // failure injected by the caller (tests)
};
const char* toString(SolverStatus s);
inline bool isFailure(SolverStatus s) { return static_cast<int>(s) >= 4; }

struct SolveResult {
  SolverStatus status = SolverStatus::kFailed;
  int nlopt_result = 0;  // raw code of the backend (nlopt_result, or IPOPT's ApplicationReturnStatus)
  int evaluations = 0;   // objective evaluations (SLSQP's iterations + line-search steps)
  double cost = 0;
  double solve_us = 0;
  InputSequence inputs{};
};

class NmpcSolver {
 public:
  // max_extra_rows: the most rows of NmpcConstraints any solve will be given.
  explicit NmpcSolver(const ControllerParams& params, int max_extra_rows = 0);
  ~NmpcSolver();
  NmpcSolver(const NmpcSolver&) = delete;
  NmpcSolver& operator=(const NmpcSolver&) = delete;

  // Solves from `guess` (projected onto the constraints first), with `extra`'s rows beside the
  // rate limits. Never throws; the status says whether the returned inputs may be flown.
  SolveResult solve(const NmpcProblem& problem, const InputSequence& guess,
                    NmpcConstraints* extra = nullptr);

  // J_N + L_o + L_p at inputs u (SI units); fills grad[2N] when grad != nullptr.
  double cost(const NmpcProblem& problem, const InputSequence& u, double* grad);
  // Predicted states s(k..k+N) under inputs u.
  void predict(const StateVector& s0, const InputSequence& u, StateSequence& states) const;
  // True when u is finite and satisfies the bounds and rate limits within tol.
  bool feasible(const InputVector& last_command, const InputSequence& u, double tol) const;
  // Closest sequence to u (componentwise, forward in s) that satisfies every bound and rate.
  InputSequence project(const InputVector& last_command, const InputSequence& u) const;

  // The rate-limit constraints c(z) <= 0 (4N rows) and their Jacobian (row-major, 4N x 2N) in
  // the solver's scaled variables z = u / scale; scale() gives the 2N factors.
  void evaluateRateConstraints(const InputVector& last_command, const double* z, double* result,
                               double* grad) const;
  const double* scale() const { return scale_.data(); }
  // Read-only, for constraints evaluated beside the objective: the prediction model, and the
  // horizon the objective last predicted (its states, and its RK4 stages when recorded, i.e.
  // with the gradient). SLSQP evaluates the constraints at the point it has just evaluated the
  // objective at, so rows on the horizon take it from here instead of integrating it again
  // (the same operations: the same bits). Keyed by the start state and the inputs, compared
  // bit for bit.
  const VehicleModel& model() const { return model_; }
  bool horizonPredicted(const StateVector& s0, const InputSequence& u) const;
  bool horizonRecorded() const { return horizon_recorded_; }
  const StateSequence& horizonStates() const { return states_; }
  const StageTape* horizonTape() const { return tape_.data(); }
  const ControllerParams& params() const { return params_; }
  int horizon() const { return params_.horizon; }

 private:
  static double objective(unsigned n, const double* z, double* grad, void* self);
  static void rateConstraints(unsigned m, double* result, unsigned n, const double* z,
                              double* grad, void* self);
  // The same two callbacks in SlsqpSolver's form.
  static double slsqpObjective(const double* z, double* grad, void* self);
  static void slsqpConstraints(const double* z, double* result, double* jac, void* self);

  bool timeBoundHit();
  // solve()'s parts: the objective's scale from the gradient at the start, and the backends,
  // each from z_ in place (filling status and evaluations) returning the final objective.
  void scaleObjective();
  double solveSlsqp(SolveResult& r);
  double solveNlopt(SolveResult& r);
  // cost()'s gradient by the adjoint sweep over the RK4 stages the prediction recorded.
  void costGradient(const NmpcProblem& problem, const InputSequence& u, int penalised_inputs,
                    double* grad);
  void noteHorizonPrediction(const StateVector& s0, const InputSequence& u, bool recorded);
  double scaledCost(const double* z, double* grad);
  // IPOPT backend (nmpc_ipopt.cpp): solves from z_ in place, fills status and evaluations.
  double solveIpopt(SolveResult& r);
  friend class IpoptNmpcProblem;

  ControllerParams params_;
  VehicleModel model_;
  SlsqpSolver slsqp_;               // the default backend
  nlopt_opt_s* opt_ = nullptr;      // backend kNlopt: Debian's libnlopt, for comparison
  const NmpcProblem* problem_ = nullptr;  // valid during solve()
  NmpcConstraints* extra_ = nullptr;      // valid during solve()
  double objective_scale_ = 1.0;          // set per solve()
  double solve_cpu_start_s_ = 0;          // thread CPU time at the start of solve()
  bool time_bound_hit_ = false;
  std::chrono::steady_clock::time_point solve_wall_start_{};  // wall clock at the start of solve()
  // Workspaces, sized once.
  std::array<double, 2 * kMaxHorizon> scale_{};
  std::array<double, 2 * kMaxHorizon> lb_{}, ub_{};  // bounds of z
  std::array<double, 2 * kMaxHorizon> z_{};
  std::array<double, 2 * kMaxHorizon> grad_u_{};
  InputSequence u_{};
  StateSequence states_{};
  std::array<StateVector, kMaxHorizon + 1> dcost_ds_{};
  std::vector<StageTape> tape_;  // RK4 stages of the last prediction with gradient (N x 4 x substeps)
  StateVector predicted_from_ = StateVector::Zero();  // noteHorizonPrediction's key
  InputSequence predicted_inputs_{};
  bool horizon_predicted_ = false, horizon_recorded_ = false;
};

}  // namespace skein
