#pragma once
// Controller parameters. Defaults are the paper's values (Table 1, section 4) where it gives them,
// and this project's tuned SI weights where it does not (see deploy/scenarios/paper_arrow.yaml).
#include <string>

#include "skein/model/types.hpp"
#include "skein/model/vehicle.hpp"

namespace skein {

struct InputBounds {  // Table 1, (3.10)
  double speed_min_mps = 100;
  double speed_max_mps = 200;
  double roll_max_rad = degToRad(30);
  double speed_rate_max_mps2 = 20;
  double roll_rate_max_radps = degToRad(20);
};

// Weights of (3.2). Errors are in SI (m, rad, m/s); the cost is dimensionless.
struct TrackingWeights {
  double q_position = 1e-4;   // per m^2
  double q_heading = 20;      // per rad^2 (a look-ahead, see paper_arrow.yaml)
  double q_speed = 1e-3;      // per (m/s)^2
  double qn_position = 5e-4;  // terminal (s = N)
  double qn_heading = 80;
  double qn_speed = 1e-3;
  double p_speed = 1e-4;  // per (m/s)^2 of v^c - v_r
  double p_roll = 0.05;   // per rad^2 of gamma^c - gamma_r
};

struct ObstaclePenaltyParams {  // (3.3), (3.4)
  double danger_distance_m = 2000;  // l_D
  double min_clearance_m = 100;     // l_M
  double weight_per_m = 30;         // a, cost per metre of clearance per step
};

struct InterUavPenaltyParams {  // (3.6), (3.7)
  double protection_radius_m = 200;  // d_D
  double collision_radius_m = 20;    // d_M
  double weight_per_m = 0.15;        // b, cost per metre of separation per step
};

enum class SolverBackend {
  kSlsqp,   // SLSQP: NLopt's algorithm on workspaces sized once (the default, no allocation)
  kIpopt,   // IPOPT, exact first derivatives, limited-memory quasi-Newton Hessian (benchmarks)
  kNlopt,   // SLSQP through Debian's libnlopt (NLOPT_LD_SLSQP): same iterates up to round-off, mallocs per solve
};
const char* toString(SolverBackend b);
bool ipoptAvailable();  // whether this build has the IPOPT backend

struct SolverOptions {
  SolverBackend backend = SolverBackend::kSlsqp;
  int max_iterations = 100;    // bound on objective evaluations
  double max_time_s = 0.25;    // bound on one solve, in this thread's CPU time (pauses do not count)
  double ftol_rel = 1e-7;
  double xtol_rel = 1e-6;
  int model_substeps = 2;      // RK4 sub-steps of the prediction model
  int plant_substeps = 8;      // RK4 sub-steps of the simulated vehicle (at least as fine)
  bool analytic_gradients = true;  // false: central finite differences (benchmark baseline)
  bool warm_start = true;          // shifted previous plan as the initial guess
};

// How UAVs keep apart. kPaper is the paper's method, (3.3)-(3.8): soft penalties over
// the N-step horizon, the lower-priority UAV of a pair avoids. kSafe adds, on top of the same
// cost, hard constraints over a look-ahead well beyond N (see SafetyParams) that every UAV keeps
// with every neighbour, and makes each slot's desired heading, speed and roll its own motion.
enum class AvoidanceMode { kSafe, kPaper };
const char* toString(AvoidanceMode m);

// Safe mode (controller.safety). The plan is u(k..k+N-1) free, then u(k+N-1) held: a committed
// constant-turn manoeuvre that every UAV publishes over lookahead_steps (the plan's points) and
// predicts for obstacles over obstacle_lookahead_steps. At every step s of the look-ahead:
// - each pair stays on its own side of a plane between the two UAVs' previous plans, buffered
//   by separation_m / 2 (both UAVs keep it, so the pair is separation_m apart whatever both do);
// - each UAV stays obstacle_margin_m outside every obstacle.
struct SafetyParams {
  int lookahead_steps = 20;           // L >= N: points s = 0..L of the published plan
  int obstacle_lookahead_steps = 40;  // >= L: steps of the escape turns checked against obstacles
  // >= obstacle_lookahead_steps: the same against moving obstacles, which can come from far
  // beyond what the UAV reaches in obstacle_lookahead_steps (100 m/s: 4 km in 40 s).
  int moving_lookahead_steps = 80;
  double separation_m = 120;          // hard separation of any pair (> 2 d_M)
  double obstacle_margin_m = 60;      // hard clearance from every obstacle's edge
  // Far from the slot with an obstacle in the way, the cost tracks a form-up path planned round
  // the obstacles over a minute (formup_guide.hpp) instead of the slot. Shapes the cost only.
  bool formup_guide = true;
  // Closing on the slot's track at a steeper angle than an arc at 18 deg of roll can turn out
  // of, the cost tracks that arc instead (arrival_envelope.hpp). Shapes the cost only.
  bool arrival_envelope = true;
};

struct ControllerParams {
  AvoidanceMode avoidance = AvoidanceMode::kSafe;
  SafetyParams safety;
  int horizon = 5;   // N
  double dt_s = 0.5; // Ts
  VehicleParams vehicle;
  InputBounds bounds;
  TrackingWeights weights;
  ObstaclePenaltyParams obstacle;
  InterUavPenaltyParams inter_uav;
  SolverOptions solver;
  int max_plan_age_steps = 5;  // older neighbour plans are stale (the plan topic's lifespan)

  double speedStepMax() const { return bounds.speed_rate_max_mps2 * dt_s; }
  double rollStepMax() const { return bounds.roll_rate_max_radps * dt_s; }
  bool safe() const { return avoidance == AvoidanceMode::kSafe; }
  // Steps of the published plan: L in safe mode, N in paper mode.
  int planLength() const { return safe() ? safety.lookahead_steps : horizon; }
  // Steps the solver predicts: the obstacle look-ahead in safe mode, N in paper mode.
  int predictionSteps() const { return safe() ? safety.obstacle_lookahead_steps : horizon; }
};

// Returns an empty string when valid, otherwise "key: value: what was expected".
std::string validate(const ControllerParams& p);

}  // namespace skein
