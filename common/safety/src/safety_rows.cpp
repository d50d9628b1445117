// Safe mode's rows beside the NMPC: the look-ahead beyond the horizon (nominal tail, escape
// turns) and the hard separation and clearance rows evaluated on it, with their Jacobian.
#include "skein/safety/safety_rows.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace skein {

namespace {
constexpr double kSafetyRowScale_m = 100;  // safety rows enter SLSQP in units of 100 m
}  // namespace

SafetyRows::SafetyRows(const NmpcSolver& solver)
    : solver_(solver), params_(solver.params()), model_(solver.model()) {}

SafetyRows& SafetyRows::bind(const NmpcProblem& problem, const SafetyProblem& safety) {
  problem_ = &problem;
  safety_ = &safety;
  return *this;
}

InputVector SafetyRows::tailCommand(const LookaheadTail& tail, const InputSequence& u,
                                    const StateVector& x, int s, double* droll_dheading) const {
  const int N = params_.horizon;
  const double target = tail.heading_rad + tail.turn_rate_radps * (s - N) * params_.dt_s;
  const double raw = tail.roll_rad + kTailHeadingGain * wrapAngle(target - x[kHeading]);
  const double lim = params_.bounds.roll_max_rad;
  InputVector cmd;
  cmd << u[N - 1][kCmdSpeed], std::clamp(raw, -lim, lim);
  if (droll_dheading) *droll_dheading = std::abs(raw) < lim ? -kTailHeadingGain : 0.0;
  return cmd;
}

void SafetyRows::predictLookahead(const StateVector& s0, const InputSequence& u,
                                  const LookaheadTail& tail, int steps,
                                  LookaheadStates& states) const {
  const int N = params_.horizon;
  states[0] = s0;
  for (int s = 0; s < steps; ++s) {
    if (s < N)
      states[s + 1] = model_.step(states[s], u[s], params_.dt_s, params_.solver.model_substeps);
    else
      states[s + 1] = model_.step(states[s], tailCommand(tail, u, states[s], s, nullptr),
                                  params_.dt_s, 1);
  }
}

InputVector SafetyRows::escapeCommand(LookaheadKind kind, const InputVector& previous,
                                      bool ramping[2]) const {
  const InputBounds& b = params_.bounds;
  const bool fast = kind == LookaheadKind::kEscapeLeftFast || kind == LookaheadKind::kEscapeRightFast ||
                    kind == LookaheadKind::kEscapeLevelFast;
  const bool left = kind == LookaheadKind::kEscapeLeft || kind == LookaheadKind::kEscapeLeftFast;
  const bool level = kind == LookaheadKind::kEscapeLevelSlow || kind == LookaheadKind::kEscapeLevelFast;
  const double target[2] = {fast ? b.speed_max_mps : b.speed_min_mps,
                            level ? 0.0 : (left ? -b.roll_max_rad : b.roll_max_rad)};
  const double step[2] = {params_.speedStepMax(), params_.rollStepMax()};
  InputVector cmd;
  for (int i = 0; i < 2; ++i) {
    const double d = target[i] - previous[i];
    ramping[i] = std::abs(d) > step[i];
    cmd[i] = ramping[i] ? previous[i] + (d > 0 ? step[i] : -step[i]) : target[i];
  }
  return cmd;
}

void SafetyRows::predictEscape(const StateVector& s0, const InputSequence& u, LookaheadKind kind,
                               int steps, LookaheadStates& states) const {
  const int N = params_.horizon;
  states[0] = s0;
  InputVector cmd = u[N - 1];
  bool ramping[2];
  for (int s = 0; s < steps; ++s) {
    if (s < N) {
      states[s + 1] = model_.step(states[s], u[s], params_.dt_s, params_.solver.model_substeps);
    } else {
      cmd = escapeCommand(kind, cmd, ramping);
      states[s + 1] = model_.step(states[s], cmd, params_.dt_s, 1);
    }
  }
}

namespace {
// The smallest roll the disc is drawn with (rad): below it the disc's radius would grow without
// bound (and its gradient with it); 2 degrees of roll at 200 m/s is a 117 km disc.
constexpr double kDiscMinRoll_rad = 0.035;
}  // namespace

EscapeDisc escapeDisc(const StateVector& x, LookaheadKind side, double g) {
  const double sigma = side == LookaheadKind::kEscapeLeft ? -1.0 : 1.0;
  const double roll = std::max(sigma * x[kRoll], kDiscMinRoll_rad);
  const double radius = x[kSpeed] * x[kSpeed] / (g * std::tan(roll));
  // Headings clockwise from north: the right normal of (sin psi, cos psi) is (cos psi, -sin psi).
  const Position n(sigma * std::cos(x[kHeading]), -sigma * std::sin(x[kHeading]));
  return {x.head<2>() + radius * n, radius};
}

double escapeDiscClearance(const StateVector& x, LookaheadKind side, double g,
                           const Position& obstacle_centre, double* grad) {
  const EscapeDisc disc = escapeDisc(x, side, g);
  const Position d = disc.centre - obstacle_centre;
  const double dist = d.norm();
  if (grad) {
    const double sigma = side == LookaheadKind::kEscapeLeft ? -1.0 : 1.0;
    const Position e = dist > 1e-9 ? Position(d / dist) : Position(0, 0);
    const double c = std::cos(x[kHeading]), s = std::sin(x[kHeading]);
    const double roll = sigma * x[kRoll];
    const bool floored = roll < kDiscMinRoll_rad;
    const double t = std::tan(floored ? kDiscMinRoll_rad : roll);
    // d value / d radius: the centre moves along n, the disc grows.
    const double d_radius = sigma * (e.x() * c - e.y() * s) - 1.0;
    grad[kX] = e.x();
    grad[kY] = e.y();
    grad[kHeading] = disc.radius_m * sigma * (-e.x() * s - e.y() * c);
    grad[kSpeed] = d_radius * 2 * x[kSpeed] / (g * t);
    grad[kRoll] = floored ? 0.0 : d_radius * (-sigma * disc.radius_m * (1 + t * t) / t);
  }
  return dist - disc.radius_m;
}

namespace {
// d value / d p of a row at position x, and its value.
double rowValue(const SafetyRow& row, const StateVector& x, double& gx, double& gy) {
  if (row.kind == SafetyRow::kPlane) {
    gx = row.ax;
    gy = row.ay;
    return row.ax * x[kX] + row.ay * x[kY];
  }
  const double dx = x[kX] - row.ax, dy = x[kY] - row.ay;
  const double d = std::hypot(dx, dy);
  gx = d > 1e-9 ? dx / d : 0.0;
  gy = d > 1e-9 ? dy / d : 0.0;
  return d;
}
}  // namespace

void SafetyRows::evaluate(const double* z, double* result, double* jac) {
  // Safe mode's hard constraints on positions of the look-ahead, c(z) <= 0 in units
  // of kSafetyRowScale_m, with d s / d z carried forward (tangent RK4). Rows come grouped as
  // SafeFormationController sorts them: every row at s <= N first (one pass over the horizon), then the
  // rows beyond N of each continuation (one pass each, from s(k+N)), each group by step.
  const int N = params_.horizon;
  const double* scale = solver_.scale();
  for (int s = 0; s < N; ++s) {
    u_[s][0] = z[2 * s] * scale[2 * s];
    u_[s][1] = z[2 * s + 1] * scale[2 * s + 1];
  }
  int r = 0;
  const StateVector x_n = evaluateHorizonRows(r, result, jac);
  while (r < safety_->num_rows) {
    const int start = r;
    evaluateContinuationRows(r, x_n, result, jac);
    if (r == start) ++r;  // malformed group (cannot happen: rows are sorted): skip it
  }
}

void SafetyRows::evaluateRowsAt(int& r, int s, LookaheadKind tail, const StateVector& x,
                                double* result, double* jac) const {
  // The rows from r on that sit at step s of this pass (at s <= N every continuation shares it).
  const int n = 2 * params_.horizon;
  const SafetyProblem& sp = *safety_;
  const double* scale = solver_.scale();
  for (; r < sp.num_rows && sp.rows[r].s == s && (s <= params_.horizon || sp.rows[r].tail == tail);
       ++r) {
    const SafetyRow& row = sp.rows[r];
    if (row.kind == SafetyRow::kDisc) {
      double g[5];
      const double value = escapeDiscClearance(x, row.tail, params_.vehicle.gravity_mps2,
                                               Position(row.ax, row.ay), jac ? g : nullptr);
      result[r] = (row.bound_m - value) / kSafetyRowScale_m;
      if (jac) {
        double* out = jac + static_cast<std::ptrdiff_t>(r) * n;
        for (int c = 0; c < n; ++c) {
          double v = 0;
          for (int q = 0; q < 5; ++q) v += g[q] * sens_[5 * c + q];
          out[c] = -v * scale[c] / kSafetyRowScale_m;
        }
      }
      continue;
    }
    double gx = 0, gy = 0;
    const double value = rowValue(row, x, gx, gy);
    result[r] = (row.bound_m - value) / kSafetyRowScale_m;
    if (jac) {
      double* g = jac + static_cast<std::ptrdiff_t>(r) * n;
      for (int c = 0; c < n; ++c)
        g[c] = -(gx * sens_[5 * c + kX] + gy * sens_[5 * c + kY]) * scale[c] / kSafetyRowScale_m;
    }
  }
}

StateVector SafetyRows::evaluateHorizonRows(int& r, double* result, double* jac) {
  // The horizon, shared by every continuation; leaves d s(k+N) / d u in sens_n_.
  const int N = params_.horizon, n = 2 * N;
  const int substeps = params_.solver.model_substeps;
  const NmpcProblem& pb = *problem_;
  const bool predicted = solver_.horizonPredicted(pb.state, u_);
  const bool recorded = predicted && solver_.horizonRecorded();
  const StageTape* tape = solver_.horizonTape();
  const StateSequence& states = solver_.horizonStates();
  StateVector x = pb.state;
  if (jac) std::fill(sens_.begin(), sens_.begin() + 5 * n, 0.0);
  for (int s = 1; s <= N; ++s) {
    if (jac) {
      std::fill(du_.begin(), du_.begin() + 2 * n, 0.0);
      du_[2 * (2 * (s - 1))] = 1.0;          // speed command of u(s-1)
      du_[2 * (2 * (s - 1) + 1) + 1] = 1.0;  // roll command of u(s-1)
      // s(k+s) depends on u(k..k+s-1) only: the later columns stay zero, untouched.
      if (recorded) {
        model_.tangentRecorded(&tape[static_cast<std::size_t>((s - 1) * 4 * substeps)],
                               params_.dt_s, substeps, sens_.data(), 2 * s, du_.data());
        x = states[s];
      } else {
        x = model_.stepTangent(x, u_[s - 1], params_.dt_s, substeps, sens_.data(), 2 * s,
                               du_.data());
      }
    } else {
      x = predicted ? states[s] : model_.step(x, u_[s - 1], params_.dt_s, substeps);
    }
    evaluateRowsAt(r, s, LookaheadKind::kNominal, x, result, jac);
  }
  if (jac) std::copy(sens_.begin(), sens_.begin() + 5 * n, sens_n_.begin());
  return x;
}

bool SafetyRows::ContinuationRecord::matches(const StateVector& x_n, const InputVector& u_last,
                                             const LookaheadTail& t, int needed) const {
  return valid && steps >= needed && std::memcmp(from.data(), x_n.data(), sizeof(StateVector)) == 0 &&
         std::memcmp(held.data(), u_last.data(), sizeof(InputVector)) == 0 &&
         std::memcmp(&tail, &t, sizeof(LookaheadTail)) == 0;
}

SafetyRows::ContinuationRecord& SafetyRows::continuationRecord(LookaheadKind tail,
                                                              const StateVector& x_n, int steps,
                                                              bool& replay) {
  // The record of this continuation: replayed when it was flown from the same s(k+N), u(k+N-1)
  // and tail for at least `steps` steps, else started afresh.
  const int N = params_.horizon;
  const LookaheadTail& t = safety_->tail;
  ContinuationRecord& rec = continuation_[static_cast<std::size_t>(tail)];
  replay = rec.matches(x_n, u_[N - 1], t, steps);
  if (!replay) {
    rec.valid = true;
    rec.from = x_n;
    rec.held = u_[N - 1];
    rec.tail = t;
    rec.steps = steps;
  }
  return rec;
}

void SafetyRows::evaluateContinuationRows(int& r, const StateVector& x_n, double* result,
                                          double* jac) {
  // The group of rows from r on: one continuation beyond N, flown from s(k+N). Beyond N the
  // inputs act only through s(k+N) and u(k+N-1), and x, y do not feed back into (2.1): the
  // tangent carries 5 columns (d s / d (psi, v, gamma)(k+N), d s / d u(k+N-1)) instead of 2N,
  // composed with d s(k+N) / d u at the steps that hold rows (composeContinuation).
  const int N = params_.horizon;
  const SafetyProblem& sp = *safety_;
  const LookaheadKind tail = sp.rows[r].tail;
  int last = sp.rows[r].s;
  for (int q = r; q < sp.num_rows && sp.rows[q].tail == tail; ++q) last = std::max(last, sp.rows[q].s);
  bool replay = false;
  ContinuationRecord& rec = continuationRecord(tail, x_n, last - N, replay);
  StateVector x = x_n;
  if (jac) {
    std::fill(basis_.begin(), basis_.end(), 0.0);
    basis_[5 * kBasisHeading + kHeading] = 1.0;
    basis_[5 * kBasisSpeed + kSpeed] = 1.0;
    basis_[5 * kBasisRoll + kRoll] = 1.0;
  }
  InputVector cmd = u_[N - 1];
  bool follows[2] = {true, true};
  for (int s = N + 1; s <= last; ++s) {
    ContinuationStep& st = rec.step[static_cast<std::size_t>(s - N - 1)];
    if (!replay) {
      st.ramping[0] = st.ramping[1] = false;
      st.droll_dheading = 0;
      if (tail == LookaheadKind::kNominal) {
        cmd = tailCommand(sp.tail, u_, x, s - 1, &st.droll_dheading);
        st.ramping[0] = true;  // the held speed command of u(k+N-1)
      } else {
        // A component follows u(k+N-1) only while it has moved at its rate limit ever since N.
        bool now[2];
        cmd = escapeCommand(tail, cmd, now);
        follows[0] = follows[0] && now[0];
        follows[1] = follows[1] && now[1];
        st.ramping[0] = follows[0];
        st.ramping[1] = follows[1];
      }
      st.state = model_.stepRecorded(x, cmd, params_.dt_s, 1, st.stages);
    }
    x = st.state;
    if (jac) {
      for (int c = 0; c < kBasisColumns; ++c) {
        du_[2 * c] = st.ramping[0] && c == kBasisSpeedCommand ? 1.0 : 0.0;
        du_[2 * c + 1] = tail == LookaheadKind::kNominal
                             ? st.droll_dheading * basis_[5 * c + kHeading]
                             : (st.ramping[1] && c == kBasisRollCommand ? 1.0 : 0.0);
      }
      model_.tangentRecorded(st.stages, params_.dt_s, 1, basis_.data(), kBasisColumns, du_.data());
      if (r < sp.num_rows && sp.rows[r].s == s) composeContinuation(discRowAt(r, s));
    }
    evaluateRowsAt(r, s, tail, x, result, jac);
  }
}

bool SafetyRows::discRowAt(int r, int s) const {
  const SafetyProblem& sp = *safety_;
  for (; r < sp.num_rows && sp.rows[r].s == s; ++r)
    if (sp.rows[r].kind == SafetyRow::kDisc) return true;
  return false;
}

void SafetyRows::composeContinuation(bool full_state) {
  // d s(k+s) / d u = d s / d s(k+N) . d s(k+N) / d u + d s / d u(k+N-1), the rows of sens_
  // evaluateRowsAt reads: x, y, and psi, v, gamma too for a step with a kDisc row. x, y do not
  // feed back into (2.1): d p(k+s) / d p(k+N) is the identity (the sn[q] term), while psi, v,
  // gamma carry theirs in the basis columns.
  const int n = 2 * params_.horizon;
  const int speed_cmd = n - 2, roll_cmd = n - 1;  // the columns of u(k+N-1)
  for (int c = 0; c < n; ++c) {
    const double* sn = sens_n_.data() + 5 * c;
    for (int q = kX; q <= (full_state ? kRoll : kY); ++q) {
      const double identity = q <= kY ? sn[q] : 0.0;
      double v = identity + basis_[5 * kBasisHeading + q] * sn[kHeading] +
                 basis_[5 * kBasisSpeed + q] * sn[kSpeed] + basis_[5 * kBasisRoll + q] * sn[kRoll];
      if (c == speed_cmd) v += basis_[5 * kBasisSpeedCommand + q];
      if (c == roll_cmd) v += basis_[5 * kBasisRollCommand + q];
      sens_[5 * c + q] = v;
    }
  }
}

double SafetyRows::violation(const InputSequence& u) {
  const SafetyProblem& sp = *safety_;
  if (sp.num_rows == 0) return -std::numeric_limits<double>::infinity();
  const double* scale = solver_.scale();
  std::array<double, 2 * kMaxHorizon> z{};
  for (int s = 0; s < params_.horizon; ++s) {
    z[2 * s] = u[s][0] / scale[2 * s];
    z[2 * s + 1] = u[s][1] / scale[2 * s + 1];
  }
  std::array<double, kMaxSafetyRows> rows{};
  evaluate(z.data(), rows.data(), nullptr);
  double worst = -std::numeric_limits<double>::infinity();
  for (int r = 0; r < sp.num_rows; ++r) worst = std::max(worst, rows[r] * kSafetyRowScale_m);
  return worst;
}

}  // namespace skein
