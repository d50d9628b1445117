#pragma once
// The NMPC of (3.9)-(3.10): minimise J_N + L_o + L_p over u(k..k+N-1) with SLSQP (NLopt's
// algorithm, common/src/slsqp.cpp), analytic gradients (adjoint of the RK4 map), box bounds and
// linear rate-limit constraints. All memory is sized at construction (acados style): solve()
// neither allocates (default backend) nor throws.
#include <array>
#include <cstdint>
#include <vector>

#include "skein/obstacle.hpp"
#include "skein/params.hpp"
#include "skein/slsqp.hpp"
#include "skein/types.hpp"
#include "skein/vehicle.hpp"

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
  int num_obstacles = 0;  // obstacles whose penalty is active at k (held over the horizon)
  std::array<Obstacle, kMaxActiveObstacles> obstacles{};
  int num_avoided = 0;  // higher-priority neighbours inside 2 d_D, aligned to k..k+N
  std::array<PositionTrajectory, kMaxAvoidedNeighbours> avoided{};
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
  explicit NmpcSolver(const ControllerParams& params);
  ~NmpcSolver();
  NmpcSolver(const NmpcSolver&) = delete;
  NmpcSolver& operator=(const NmpcSolver&) = delete;

  // Solves from `guess` (projected onto the constraints first). Never throws; the status says
  // whether the returned inputs may be flown.
  SolveResult solve(const NmpcProblem& problem, const InputSequence& guess);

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
  double scaledCost(const double* z, double* grad);
  // IPOPT backend (nmpc_ipopt.cpp): solves from z_ in place, fills status and evaluations.
  double solveIpopt(SolveResult& r);
  friend class IpoptNmpcProblem;

  ControllerParams params_;
  VehicleModel model_;
  SlsqpSolver slsqp_;               // the default backend
  nlopt_opt_s* opt_ = nullptr;      // backend kNlopt: Debian's libnlopt, for comparison
  const NmpcProblem* problem_ = nullptr;  // valid during solve()
  double objective_scale_ = 1.0;          // set per solve()
  double solve_cpu_start_s_ = 0;          // thread CPU time at the start of solve()
  bool time_bound_hit_ = false;
  unsigned evaluations_since_clock_ = 0;
  // Workspaces, sized once.
  std::array<double, 2 * kMaxHorizon> scale_{};
  std::array<double, 2 * kMaxHorizon> lb_{}, ub_{};  // bounds of z
  std::array<double, 2 * kMaxHorizon> z_{};
  std::array<double, 2 * kMaxHorizon> grad_u_{};
  InputSequence u_{};
  StateSequence states_{};
  std::array<StateVector, kMaxHorizon + 1> dcost_ds_{};
  std::vector<StageTape> tape_;  // RK4 stages of the last prediction with gradient (N x 4 x substeps)
};

}  // namespace skein
