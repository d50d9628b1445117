#pragma once
// Safe mode's hard rows (docs/safe-mode.md): the look-ahead beyond the horizon (the nominal
// tail and the escape turns) and the separation and clearance rows on it, added to the paper's
// problem through NmpcSolver's NmpcConstraints. The rows take the horizon the objective has just
// predicted, its RK4 stages, the variable scaling and the vehicle model from the solver.
#include <array>

#include "skein/controller/nmpc.hpp"

namespace skein {

constexpr int kMaxSafetyRows = 256;  // separation and clearance rows per solve

// States over the look-ahead, s = 0..L_obs: u(k+N-1) is held beyond the horizon.
using LookaheadStates = std::array<StateVector, kMaxObstacleLookahead + 1>;

// A hard constraint on the position p(k+s), in metres:
//   kPlane:  normal . p(k+s) >= bound_m       (stay on this UAV's side of a separating plane)
//   kCircle: |p(k+s) - centre| >= bound_m     (stay outside an obstacle plus its margin)
// Beyond the horizon (s > N) a row is taken on one of three continuations of the plan: the
// nominal look-ahead (LookaheadTail: what is published, for separating planes) or an escape
// turn to the left or right (obstacles: roll commanded to the bound away from the obstacle and
// speed to its minimum, both at the rate limits). An obstacle row on the escape turn keeps the
// UAV where it can still turn away from that obstacle: a conflict is seen as early as it
// becomes hard to avoid.
// Against a moving obstacle a turn at the slowest speed is no escape when the obstacle chases
// the UAV: there the escapes are also the turns at the fastest speed and level flight at
// either speed (roll to zero), and the one that clears it is chosen (escape_side.hpp).
enum class LookaheadKind : int {
  kNominal = 0,
  kEscapeLeft = 1,   // roll to -bound, speed to its minimum
  kEscapeRight = 2,  // roll to +bound, speed to its minimum
  kEscapeLeftFast = 3,
  kEscapeRightFast = 4,
  kEscapeLevelSlow = 5,
  kEscapeLevelFast = 6,
};
constexpr int kNumLookaheadKinds = 7;
constexpr int kNumEscapes = kNumLookaheadKinds - 1;  // escape e is LookaheadKind(1 + e)
constexpr LookaheadKind escapeKind(int e) { return static_cast<LookaheadKind>(1 + e); }

//   kDisc:   on an escape turn only: the turn's osculating disc at s (centre p + rho n, rho =
//            v^2 / (g tan gamma), n the turn side's normal) stays bound_m outside the centre:
//            |c_disc - centre| - rho >= bound_m. Beyond s the escape's curvature only grows
//            (roll held at its bound, speed falling to its minimum), so the rest of the turn
//            stays inside that disc (Tait-Kneser): the UAV can loiter clear of the obstacle
//            forever, a backup that does not end when the look-ahead does.
struct SafetyRow {
  enum Kind : int { kPlane = 0, kCircle = 1, kDisc = 2 };
  Kind kind = kPlane;
  int s = 1;            // step of the look-ahead, 1..L_obs
  LookaheadKind tail = LookaheadKind::kNominal;  // continuation beyond N
  double ax = 0, ay = 0;  // kPlane: unit normal; kCircle: the centre
  double bound_m = 0;
  int source = 0;       // the neighbour's id (kPlane) or the obstacle's index (kCircle)
};

// The osculating disc of an escape turn (kDisc) at state x: its centre and radius, and the
// row's value |centre - obstacle| - radius with its gradient in the state (x, y, psi, v,
// gamma) when grad != nullptr. A roll not yet on the turn's side counts as a small one (a
// very large disc): the row then asks for the turn to be under way.
struct EscapeDisc {
  Position centre = Position::Zero();
  double radius_m = 0;
};
EscapeDisc escapeDisc(const StateVector& x, LookaheadKind side, double gravity_mps2);
double escapeDiscClearance(const StateVector& x, LookaheadKind side, double gravity_mps2,
                           const Position& obstacle_centre, double* grad = nullptr);

// The look-ahead beyond the horizon, s > N: the speed command u(k+N-1) held and the roll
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

// Safe mode's part of one UAV's problem at step k.
struct SafetyProblem {
  LookaheadTail tail;  // how the look-ahead goes on beyond the horizon
  int num_rows = 0;
  std::array<SafetyRow, kMaxSafetyRows> rows{};  // sorted as SafetyRows::evaluate walks them
};

// The rows of a SafetyProblem as constraints of the solver they were made with, and the
// look-ahead they are taken on. All memory is sized at construction.
class SafetyRows : public NmpcConstraints {
 public:
  explicit SafetyRows(const NmpcSolver& solver);
  SafetyRows(const SafetyRows&) = delete;
  SafetyRows& operator=(const SafetyRows&) = delete;

  // The rows of `safety` on `problem` for the next evaluations (both must outlive them).
  SafetyRows& bind(const NmpcProblem& problem, const SafetyProblem& safety);
  int rows() const override { return safety_ ? safety_->num_rows : 0; }
  // c(z) <= 0 in units of 100 m (scaled variables z), with the Jacobian (row-major,
  // rows x 2N) when jac != nullptr.
  void evaluate(const double* z, double* result, double* jac) override;
  // The largest violation, in metres, of the bound rows by inputs u (<= 0: none).
  double violation(const InputSequence& u);

  // Predicted states s(k..k+steps) of the nominal look-ahead (beyond N: LookaheadTail): the
  // same integration as NmpcSolver::predict for s <= N, one RK4 step per period beyond.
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

 private:
  // evaluate's passes; r is the next row to evaluate, advanced past those evaluated.
  void evaluateRowsAt(int& r, int s, LookaheadKind tail, const StateVector& x, double* result,
                      double* jac) const;
  StateVector evaluateHorizonRows(int& r, double* result, double* jac);
  void evaluateContinuationRows(int& r, const StateVector& x_n, double* result, double* jac);
  void composeContinuation(bool full_state);  // full_state: psi, v, gamma as well as x, y
  bool discRowAt(int r, int s) const;          // a kDisc row among those from r at step s

  // The last flight of each continuation beyond N: a pass at a point already flown
  // (violation() at the solution; SLSQP's gradient after a line-search value) takes the states
  // and RK4 stages from here instead of integrating again (the same operations: the same bits).
  // Keyed by what the continuation depends on, compared bit for bit.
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
  ContinuationRecord& continuationRecord(LookaheadKind tail, const StateVector& x_n, int steps,
                                         bool& replay);

  const NmpcSolver& solver_;
  const ControllerParams& params_;
  const VehicleModel& model_;
  const NmpcProblem* problem_ = nullptr;
  const SafetyProblem* safety_ = nullptr;
  InputSequence u_{};
  std::array<double, 5 * 2 * kMaxHorizon> sens_{};  // d s / d u of the look-ahead (tangent)
  std::array<double, 2 * 2 * kMaxHorizon> du_{};    // d u / d z of one look-ahead step
  std::array<double, 5 * 2 * kMaxHorizon> sens_n_{};  // d s(k+N) / d u, where the tails start
  // Tangent columns beyond N: d s / d psi, v, gamma at k+N and d s / d u(k+N-1).
  enum : int {
    kBasisHeading = 0, kBasisSpeed = 1, kBasisRoll = 2, kBasisSpeedCommand = 3,
    kBasisRollCommand = 4, kBasisColumns = 5
  };
  std::array<double, 5 * kBasisColumns> basis_{};
  std::array<ContinuationRecord, kNumLookaheadKinds> continuation_{};  // by LookaheadKind
};

}  // namespace skein
