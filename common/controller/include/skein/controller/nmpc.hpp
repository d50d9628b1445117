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

constexpr int kMaxSafetyRows = 256;  // safe mode: separation and clearance rows per solve

using InputSequence = std::array<InputVector, kMaxHorizon>;
using StateSequence = std::array<StateVector, kMaxHorizon + 1>;
// States over safe mode's look-ahead, s = 0..L_obs: u(k+N-1) is held beyond the horizon.
using LookaheadStates = std::array<StateVector, kMaxObstacleLookahead + 1>;

// A hard constraint of safe mode on the position p(k+s), in metres:
//   kPlane:  normal . p(k+s) >= bound_m       (stay on this UAV's side of a separating plane)
//   kCircle: |p(k+s) - centre| >= bound_m     (stay outside an obstacle plus its margin)
// Beyond the horizon (s > N) a row is taken on one of three continuations of the plan: the
// nominal look-ahead (LookaheadTail: what is published, for separating planes) or an escape
// turn to the left or right (obstacles: roll commanded to the bound away from the obstacle and
// speed to its minimum, both at the rate limits). An obstacle row on the escape turn keeps the
// UAV where it can still turn away from that obstacle: a safe set of fixed-wing practice, which
// sees a conflict as early as it becomes hard to avoid, not 2.5 s before.
enum class LookaheadKind : int { kNominal = 0, kEscapeLeft = 1, kEscapeRight = 2 };

struct SafetyRow {
  enum Kind : int { kPlane = 0, kCircle = 1 };
  Kind kind = kPlane;
  int s = 1;            // step of the look-ahead, 1..L_obs
  LookaheadKind tail = LookaheadKind::kNominal;  // continuation beyond N
  double ax = 0, ay = 0;  // kPlane: unit normal; kCircle: the centre
  double bound_m = 0;
  int source = 0;       // the neighbour's id (kPlane) or the obstacle's index (kCircle)
};

struct DesiredState {  // x^d of (2.6): [x^d, y^d, psi_r, v_r]
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 0;
};

// Safe mode's look-ahead beyond the horizon, s > N: the speed command u(k+N-1) held and the roll
// commanded by a heading-hold law towards the slot's heading (which turns with the formation):
// gamma^c = sat(roll_rad + kTailHeadingGain wrap(heading_rad + turn_rate_radps (s - N) Ts - psi)).
// A UAV that approaches its slot at an angle is predicted to turn parallel to the formation,
// not to fly on straight across it.
struct LookaheadTail {
  double heading_rad = 0;      // the slot's heading at k+N
  double turn_rate_radps = 0;  // the reference's turn rate at k+N
  double roll_rad = 0;         // the slot's coordinated-turn roll at k+N
};
constexpr double kTailHeadingGain = 1.5;  // rad of roll per rad of heading error (~10 s to align)

struct NmpcProblem {
  StateVector state = StateVector::Zero();         // s(k)
  InputVector last_command = InputVector::Zero();  // u applied at k-1 (rate limits hold against it)
  std::array<DesiredState, kMaxHorizon + 1> desired{};  // s = 0..N
  std::array<InputVector, kMaxHorizon> desired_input{};  // u^d, s = 0..N-1
  int num_obstacles = 0;  // obstacles whose penalty is active at k (held over the horizon)
  std::array<Obstacle, kMaxActiveObstacles> obstacles{};
  int num_avoided = 0;  // higher-priority neighbours inside 2 d_D, aligned to k..k+N
  std::array<PositionTrajectory, kMaxAvoidedNeighbours> avoided{};
  LookaheadTail tail;  // safe mode: how the look-ahead goes on beyond the horizon
  // (3.2) weighs u(k+N-1) only through x(k+N); true: also by P (safe mode holds it beyond N).
  bool weigh_last_input = false;
  int num_safety_rows = 0;  // safe mode's hard constraints (none in paper mode)
  std::array<SafetyRow, kMaxSafetyRows> safety_rows{};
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
  // Predicted states s(k..k+steps) of safe mode's look-ahead (beyond N: LookaheadTail): the
  // same integration as predict() for s <= N, one RK4 step per period beyond.
  void predictLookahead(const StateVector& s0, const InputSequence& u, const LookaheadTail& tail,
                        int steps, LookaheadStates& states) const;
  // Predicted states of an escape turn (LookaheadKind) beyond N, s = 0..steps.
  void predictEscape(const StateVector& s0, const InputSequence& u, LookaheadKind kind, int steps,
                     LookaheadStates& states) const;
  // The command of look-ahead step s >= N from state x; *droll_dheading receives its derivative
  // in the heading (0 when saturated).
  InputVector tailCommand(const LookaheadTail& tail, const InputSequence& u, const StateVector& x,
                          int s, double* droll_dheading) const;
  // The command of escape step s >= N given the previous command; *ramping[i] says whether
  // component i still moves at its rate limit (then it follows u(k+N-1)'s, else it is constant).
  InputVector escapeCommand(LookaheadKind kind, const InputVector& previous, bool ramping[2]) const;
  // The largest violation, in metres, of the problem's safety rows by inputs u (<= 0: none).
  double safetyViolation(const NmpcProblem& problem, const InputSequence& u);
  // True when u is finite and satisfies the bounds and rate limits within tol.
  bool feasible(const InputVector& last_command, const InputSequence& u, double tol) const;
  // Closest sequence to u (componentwise, forward in s) that satisfies every bound and rate.
  InputSequence project(const InputVector& last_command, const InputSequence& u) const;

  // The rate-limit constraints c(z) <= 0 (4N rows) and their Jacobian (row-major, 4N x 2N) in
  // the solver's scaled variables z = u / scale; scale() gives the 2N factors.
  void evaluateRateConstraints(const InputVector& last_command, const double* z, double* result,
                               double* grad) const;
  const double* scale() const { return scale_.data(); }
  // Safe mode's rows of `problem` c(z) <= 0 (in units of 100 m, scaled variables z), with their
  // Jacobian (row-major, rows x 2N) when jac != nullptr.
  void evaluateSafetyRows(const NmpcProblem& problem, const double* z, double* result, double* jac);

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
  double solveSlsqp(const NmpcProblem& problem, SolveResult& r);
  double solveNlopt(SolveResult& r);
  // cost()'s gradient by the adjoint sweep over the RK4 stages the prediction recorded.
  void costGradient(const NmpcProblem& problem, const InputSequence& u, int penalised_inputs,
                    double* grad);
  // evaluateSafetyRows' passes; r is the next row to evaluate, advanced past those evaluated.
  void evaluateRowsAt(const NmpcProblem& problem, int& r, int s, LookaheadKind tail,
                      const StateVector& x, double* result, double* jac) const;
  StateVector evaluateHorizonRows(const NmpcProblem& problem, int& r, double* result, double* jac);
  void evaluateContinuationRows(const NmpcProblem& problem, int& r, const StateVector& x_n,
                                double* result, double* jac);
  void composeContinuation();
  // The horizon the objective last predicted (states_, and tape_ when `recorded`): SLSQP evaluates
  // the constraints at the point it has just evaluated the objective at, and the safety rows
  // take the horizon from there instead of integrating it again (the same operations: the same
  // bits). Keyed by the start state and the inputs, compared bit for bit.
  void noteHorizonPrediction(const StateVector& s0, const InputSequence& u, bool recorded);
  bool horizonPredicted(const StateVector& s0, const InputSequence& u) const;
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
  std::chrono::steady_clock::time_point solve_wall_start_{};  // wall clock at the start of solve()
  // Workspaces, sized once.
  std::array<double, 2 * kMaxHorizon> scale_{};
  std::array<double, 2 * kMaxHorizon> lb_{}, ub_{};  // bounds of z
  std::array<double, 2 * kMaxHorizon> z_{};
  std::array<double, 2 * kMaxHorizon> grad_u_{};
  InputSequence u_{};
  StateSequence states_{};
  std::array<StateVector, kMaxHorizon + 1> dcost_ds_{};
  std::array<double, 5 * 2 * kMaxHorizon> sens_{};  // d s / d u of the look-ahead (tangent)
  std::array<double, 2 * 2 * kMaxHorizon> du_{};    // d u / d z of one look-ahead step
  std::array<double, 5 * 2 * kMaxHorizon> sens_n_{};  // d s(k+N) / d u, where the tails start
  // Tangent columns beyond N (evaluateContinuationRows): d s / d psi, v, gamma at k+N and d s / d u(k+N-1).
  enum : int {
    kBasisHeading = 0, kBasisSpeed = 1, kBasisRoll = 2, kBasisSpeedCommand = 3,
    kBasisRollCommand = 4, kBasisColumns = 5
  };
  std::array<double, 5 * kBasisColumns> basis_{};
  std::vector<StageTape> tape_;  // RK4 stages of the last prediction with gradient (N x 4 x substeps)
  // The last flight of each continuation beyond N (evaluateContinuationRows): a pass at a point
  // already flown (safetyViolation at the solution; SLSQP's gradient after a line-search value,
  // ~2 % of its evaluations) takes the states and RK4 stages from here instead of integrating
  // again (the same operations: the same bits). Keyed by what the continuation depends on,
  // compared bit for bit.
  struct ContinuationStep {
    StateVector state = StateVector::Zero();  // after the step
    double droll_dheading = 0;
    bool ramping[2] = {false, false};
    StageTape stages[4];
  };
  struct ContinuationRecord {
    bool valid = false;
    StateVector from = StateVector::Zero();   // s(k+N)
    InputVector held = InputVector::Zero();   // u(k+N-1)
    LookaheadTail tail{};
    int steps = 0;                            // steps N+1 .. N+steps recorded
    std::array<ContinuationStep, kMaxObstacleLookahead> step{};
    bool matches(const StateVector& x_n, const InputVector& u_last, const LookaheadTail& t,
                 int needed) const;
  };
  std::array<ContinuationRecord, 3> continuation_{};  // by LookaheadKind
  ContinuationRecord& continuationRecord(const NmpcProblem& problem, LookaheadKind tail,
                                         const StateVector& x_n, int steps, bool& replay);
  StateVector predicted_from_ = StateVector::Zero();  // noteHorizonPrediction's key
  InputSequence predicted_inputs_{};
  bool horizon_predicted_ = false, horizon_recorded_ = false;
};

}  // namespace skein
