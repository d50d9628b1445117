// Start feasibility: the escape family flown with the real model, and the obstacle and pair
// tests on it (docs/safe-mode.md: what it does and does not prove). Their words:
// start_feasibility_text.cpp.
#include "skein/safety/start_feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace skein {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Below this roll (rad) a level UAV is taken as flying straight, and within it of its command a
// turning one as at its command: the heading it still gains or loses, g |droll| alpha_gamma /
// (v cos^2 roll), is below 1e-10 rad.
constexpr double kSettledRollRad = 1e-9;
// Within this speed (m/s) of its command a turning UAV is taken as at its command: it then lags
// the circle at v_c by at most 1e-3 alpha_v = 3.2 mm along the track, and its heading by at most
// g tan(roll) 1e-3 alpha_v / v^2 < 2e-6 rad (under 2 cm sideways over 113 s).
constexpr double kSettledSpeedMps = 1e-3;


// Smallest s in [0, 1] with |a + s (b - a) - c| <= r, or -1 when the segment stays farther.
double firstWithin(const Position& a, const Position& b, const Position& c, double r) {
  const Position f = a - c, d = b - a;
  const double ff = f.squaredNorm(), rr = r * r;
  if (ff <= rr) return 0;
  const double dd = d.squaredNorm(), fd = f.dot(d);
  if (dd == 0 || fd >= 0) return -1;  // not moving, or moving away
  const double disc = fd * fd - dd * (ff - rr);
  if (disc < 0) return -1;
  const double s = (-fd - std::sqrt(disc)) / dd;
  return s <= 1 ? s : -1;
}

// One rate-limited step of a command towards `to` (exactly `to` once within reach).
double stepTowards(double from, double to, double max_step) {
  if (std::abs(to - from) <= max_step) return to;
  return to > from ? from + max_step : from - max_step;
}

// Where a flight is after k periods: the state and the command applied last.
struct Flight {
  StateVector s;
  InputVector u;
  int k = 0;
};

// Flies manoeuvre m on from `f` to `steps` periods: out[f.k + 1 .. steps] are the positions. If
// `trace` is given, (*trace)[k] is the flight after k periods, for every k it flies.
void fly(const VehicleModel& model, const ControllerParams& p, int substeps, int steps,
         const EscapeManoeuvre& m, double v_target, Flight f, Position* out,
         std::vector<Flight>* trace) {
  const InputBounds& b = p.bounds;
  const double dt = p.dt_s;
  StateVector& s = f.s;
  InputVector& u = f.u;
  for (int k = f.k; k < steps; ++k) {
    if (trace != nullptr) (*trace)[static_cast<std::size_t>(k)] = {s, u, k};
    const double roll_target = (m.turn != 0 && k * dt < m.turn_s) ? m.turn * b.roll_max_rad : 0.0;
    u = escapeManoeuvreCommand(m, p, v_target, k, u);
    // Once the commands are constant for good and the state has settled on them, the rest is
    // closed-form: this saves most of the RK4 steps of the family.
    const bool for_good = m.turn == 0 || k * dt >= m.turn_s || !std::isfinite(m.turn_s);
    const bool commands_settled =
        for_good && u[kCmdRoll] == roll_target && u[kCmdSpeed] == v_target;
    if (trace == nullptr && commands_settled && roll_target == 0 &&
        std::abs(s[kRoll]) < kSettledRollRad) {
      // Level (no trace is asked of a level flight): the exact solution of (2.1), a straight line along psi with
      // v(t) = v_c + (v - v_c) exp(-t / alpha_v).
      const Position h(std::sin(s[kHeading]), std::cos(s[kHeading]));
      const Position from(s[kX], s[kY]);
      const double tau = p.vehicle.speed_lag_s, v = s[kSpeed], vc = u[kCmdSpeed];
      for (int j = k + 1; j <= steps; ++j) {
        const double t = (j - k) * dt;
        out[j] = from + (vc * t + (v - vc) * tau * (1 - std::exp(-t / tau))) * h;
      }
      return;
    }
    if (commands_settled && roll_target != 0 && std::abs(s[kRoll] - roll_target) < kSettledRollRad &&
        std::abs(s[kSpeed] - v_target) < kSettledSpeedMps) {
      // A steady turn: the circle at v_c and the commanded roll, psi(t) = psi + w t with
      // w = g tan(roll) / v_c (to the bounds above).
      const double vc = u[kCmdSpeed], w = p.vehicle.gravity_mps2 * std::tan(roll_target) / vc;
      const double psi = s[kHeading], r = vc / w;
      for (int j = k + 1; j <= steps; ++j) {
        const double a = psi + w * (j - k) * dt;
        out[j] = Position(s[kX] + r * (std::cos(psi) - std::cos(a)),
                          s[kY] + r * (std::sin(a) - std::sin(psi)));
        if (trace != nullptr) {
          StateVector sj;
          sj << out[j].x(), out[j].y(), a, vc, roll_target;
          (*trace)[static_cast<std::size_t>(j)] = {sj, u, j};
        }
      }
      return;
    }
    s = model.step(s, u, dt, substeps);
    out[k + 1] = Position(s[kX], s[kY]);
  }
  if (trace != nullptr) (*trace)[static_cast<std::size_t>(steps)] = {s, u, steps};
}

}  // namespace

double escapeSpeedTarget(const EscapeManoeuvre& m, const InputBounds& b, double start_speed_mps) {
  switch (m.speed) {
    case EscapeManoeuvre::Speed::kMin: return b.speed_min_mps;
    case EscapeManoeuvre::Speed::kMax: return b.speed_max_mps;
    case EscapeManoeuvre::Speed::kHold: break;
  }
  return std::clamp(start_speed_mps, b.speed_min_mps, b.speed_max_mps);
}

InputVector escapeManoeuvreCommand(const EscapeManoeuvre& m, const ControllerParams& p,
                                   double v_target_mps, int k, const InputVector& previous) {
  const InputBounds& b = p.bounds;
  const double roll_target = (m.turn != 0 && k * p.dt_s < m.turn_s) ? m.turn * b.roll_max_rad : 0.0;
  InputVector u;
  u[kCmdSpeed] = std::clamp(stepTowards(previous[kCmdSpeed], v_target_mps, p.speedStepMax()),
                            b.speed_min_mps, b.speed_max_mps);
  u[kCmdRoll] = std::clamp(stepTowards(previous[kCmdRoll], roll_target, p.rollStepMax()),
                           -b.roll_max_rad, b.roll_max_rad);
  return u;
}

const std::vector<EscapeManoeuvre>& escapeFamily() {
  static const std::vector<EscapeManoeuvre> family = [] {
    using S = EscapeManoeuvre::Speed;
    std::vector<EscapeManoeuvre> f;
    for (S s : {S::kHold, S::kMin, S::kMax}) f.push_back({s, 0, 0});
    for (S s : {S::kHold, S::kMin, S::kMax})
      for (int turn : {-1, 1})
        for (double t : {2.0, 4.0, 8.0, 16.0, 32.0, 64.0, kInf}) f.push_back({s, turn, t});
    return f;
  }();
  return family;
}

double defaultEscapeHorizon(const ControllerParams& p) {
  const InputBounds& b = p.bounds;
  return kPi * b.speed_max_mps / (p.vehicle.gravity_mps2 * std::tan(b.roll_max_rad)) +
         b.roll_max_rad / b.roll_rate_max_radps + p.vehicle.roll_lag_s;
}

bool EscapeSet::clearOfObstacles(int manoeuvre) const {
  return entry_obstacle[static_cast<std::size_t>(manoeuvre)] < 0;
}

StartFeasibility::StartFeasibility(std::vector<Obstacle> obstacles, const ControllerParams& params,
                                   const FeasibilityOptions& options)
    : obstacles_(std::move(obstacles)), params_(params), options_(options),
      model_(params.vehicle) {
  const double horizon = options_.horizon_s > 0 ? options_.horizon_s : defaultEscapeHorizon(params_);
  steps_ = std::max(1, static_cast<int>(std::ceil(horizon / params_.dt_s - 1e-9)));
  substeps_ = std::max(1, options_.substeps > 0 ? options_.substeps : params_.solver.model_substeps);
  separation_m_ = 2 * params_.inter_uav.collision_radius_m + options_.separation_margin_m;
}

EscapeSet StartFeasibility::escapes(const VehicleState& start) const {
  const std::vector<EscapeManoeuvre>& family = escapeFamily();
  const int n = static_cast<int>(family.size());
  EscapeSet e;
  e.steps = steps_;
  e.positions.resize(static_cast<std::size_t>(n * (steps_ + 1)));
  e.entry_s.assign(static_cast<std::size_t>(n), kInf);
  e.entry_obstacle.assign(static_cast<std::size_t>(n), -1);
  const Position p0(start.x_m, start.y_m);
  const Flight origin{start.vector(), InputVector(start.speed_mps, start.roll_rad), 0};  // the
                                                       // command held at t = 0 (UavAgentCore)
  auto row = [&](int m) { return &e.positions[static_cast<std::size_t>(m * (steps_ + 1))]; };
  // The turns held throughout first: a turn held for turn_s flies the same until its first
  // level command (period k0 = ceil(turn_s / dt_s)), so it branches off their trace there.
  std::vector<std::vector<Flight>> traces(static_cast<std::size_t>(n));
  for (int pass = 0; pass < 2; ++pass)
    for (int m = 0; m < n; ++m) {
      const EscapeManoeuvre& man = family[static_cast<std::size_t>(m)];
      const bool throughout = man.turn != 0 && !std::isfinite(man.turn_s);
      if (throughout != (pass == 0)) continue;
      const double v_target = escapeSpeedTarget(man, params_.bounds, start.speed_mps);
      Position* out = row(m);
      Flight from = origin;
      if (man.turn != 0 && !throughout) {
        int full = 0;  // the same turn and speed, held throughout
        while (!(family[static_cast<std::size_t>(full)].speed == man.speed &&
                 family[static_cast<std::size_t>(full)].turn == man.turn &&
                 !std::isfinite(family[static_cast<std::size_t>(full)].turn_s)))
          ++full;
        const int k0 = std::min(
            steps_, static_cast<int>(std::ceil(man.turn_s / params_.dt_s - 1e-9)));
        from = traces[static_cast<std::size_t>(full)][static_cast<std::size_t>(k0)];
        std::copy(row(full), row(full) + k0 + 1, out);
      } else {
        out[0] = p0;
      }
      std::vector<Flight>* trace = nullptr;
      if (throughout) {
        traces[static_cast<std::size_t>(m)].resize(static_cast<std::size_t>(steps_ + 1));
        trace = &traces[static_cast<std::size_t>(m)];
      }
      fly(model_, params_, substeps_, steps_, man, v_target, from, out, trace);
    }
  measureEscapes(p0, e);
  return e;
}

void StartFeasibility::measureEscapes(const Position& p0, EscapeSet& e) const {
  // Each manoeuvre's reach from the start and its first entry into an obstacle.
  const int n = static_cast<int>(e.entry_s.size());
  for (int m = 0; m < n; ++m) {
    const Position* out = &e.positions[static_cast<std::size_t>(m * (steps_ + 1))];
    for (int k = 0; k <= steps_; ++k) e.reach_m = std::max(e.reach_m, (out[k] - p0).norm());
    // First entry into any obstacle (grown by the margin), continuously along the chords. A
    // moving obstacle's centre is centreAt(t) with t from the test's start (x_m, y_m is where it
    // stands then); over a chord both move linearly, so the UAV's chord relative to the centre
    // is a straight segment too, tested against the centre's place at the chord's start.
    for (int k = 0; k < steps_ && e.entry_obstacle[static_cast<std::size_t>(m)] < 0; ++k) {
      double first = kInf;
      int which = -1;
      for (std::size_t j = 0; j < obstacles_.size(); ++j) {
        const Obstacle& o = obstacles_[j];
        const double r = o.radius_m + options_.clearance_margin_m;
        const double s =
            o.moving() ? firstWithin(out[k] - o.centreAt(k * params_.dt_s),
                                     out[k + 1] - o.centreAt((k + 1) * params_.dt_s),
                                     Position(0, 0), r)
                       : firstWithin(out[k], out[k + 1], o.centre(), r);
        if (s >= 0 && s < first) {
          first = s;
          which = static_cast<int>(j);
        }
      }
      if (which >= 0) {
        e.entry_s[static_cast<std::size_t>(m)] = (k + first) * params_.dt_s;
        e.entry_obstacle[static_cast<std::size_t>(m)] = which;
      }
    }
  }
}

bool StartFeasibility::obstacleConflict(const EscapeSet& e, ObstacleConflict* out) const {
  const int n = static_cast<int>(e.entry_s.size());
  int best = 0;
  for (int m = 0; m < n; ++m) {
    if (e.clearOfObstacles(m)) return false;
    if (e.entry_s[static_cast<std::size_t>(m)] > e.entry_s[static_cast<std::size_t>(best)]) best = m;
  }
  if (out != nullptr) {
    *out = ObstacleConflict{};
    for (int m = 0; m < n; ++m) out->obstacles.push_back(e.entry_obstacle[static_cast<std::size_t>(m)]);
    std::sort(out->obstacles.begin(), out->obstacles.end());
    out->obstacles.erase(std::unique(out->obstacles.begin(), out->obstacles.end()),
                         out->obstacles.end());
    out->within_s = e.entry_s[static_cast<std::size_t>(best)];
    out->best_manoeuvre = best;
    out->best_obstacle = e.entry_obstacle[static_cast<std::size_t>(best)];
  }
  return true;
}

double StartFeasibility::firstConflict(const EscapeSet& a, int i, const EscapeSet& b, int j) const {
  const Position origin(0, 0);
  for (int k = 0; k < steps_; ++k) {
    const double s = firstWithin(a.at(i, k) - b.at(j, k), a.at(i, k + 1) - b.at(j, k + 1), origin,
                                 separation_m_);
    if (s >= 0) return (k + s) * params_.dt_s;
  }
  return kInf;
}

bool StartFeasibility::pairConflict(const EscapeSet& a, const EscapeSet& b, PairConflict* out) const {
  const int n = static_cast<int>(a.entry_s.size());
  if ((a.at(0, 0) - b.at(0, 0)).norm() > a.reach_m + b.reach_m + separation_m_) return false;
  // Manoeuvres that take part: those clear of the obstacles (all, for a UAV that has none).
  auto taking = [n](const EscapeSet& e) {
    std::vector<int> clear, all;
    for (int m = 0; m < n; ++m) {
      all.push_back(m);
      if (e.clearOfObstacles(m)) clear.push_back(m);
    }
    return clear.empty() ? all : clear;
  };
  const std::vector<int> ma = taking(a), mb = taking(b);
  double latest = -1;
  int best_a = 0, best_b = 0;
  for (int i : ma)
    for (int j : mb) {
      const double t = firstConflict(a, i, b, j);
      if (!std::isfinite(t)) return false;
      if (t > latest) {
        latest = t;
        best_a = i;
        best_b = j;
      }
    }
  if (out != nullptr) {
    *out = PairConflict{};
    out->a = 0;
    out->b = 1;
    out->within_s = latest;
    out->best_a = best_a;
    out->best_b = best_b;
    // Would a manoeuvre into an obstacle have kept them apart?
    if (static_cast<int>(ma.size()) < n || static_cast<int>(mb.size()) < n) {
      for (int i = 0; i < n && !out->apart_only_through_obstacles; ++i)
        for (int j = 0; j < n && !out->apart_only_through_obstacles; ++j)
          if ((!a.clearOfObstacles(i) || !b.clearOfObstacles(j)) &&
              !std::isfinite(firstConflict(a, i, b, j)))
            out->apart_only_through_obstacles = true;
    }
  }
  return true;
}

StartFeasibilityReport checkStartFeasibility(const std::vector<VehicleState>& starts,
                                             const std::vector<Obstacle>& obstacles,
                                             const ControllerParams& params,
                                             const FeasibilityOptions& options) {
  const StartFeasibility test(obstacles, params, options);
  StartFeasibilityReport r;
  r.horizon_s = test.horizonS();
  r.separation_m = test.separationM();
  r.clearance_margin_m = options.clearance_margin_m;
  std::vector<EscapeSet> sets;
  sets.reserve(starts.size());
  for (const VehicleState& s : starts) sets.push_back(test.escapes(s));
  for (std::size_t i = 0; i < sets.size(); ++i) {
    ObstacleConflict c;
    if (test.obstacleConflict(sets[i], &c)) {
      c.uav = static_cast<int>(i);
      r.obstacle_conflicts.push_back(c);
    }
  }
  for (std::size_t i = 0; i < sets.size(); ++i)
    for (std::size_t j = i + 1; j < sets.size(); ++j) {
      PairConflict c;
      if (test.pairConflict(sets[i], sets[j], &c)) {
        c.a = static_cast<int>(i);
        c.b = static_cast<int>(j);
        r.pair_conflicts.push_back(c);
      }
    }
  return r;
}

}  // namespace skein
