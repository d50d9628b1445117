#include "skein/safety/formup_guide.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skein {

namespace {
constexpr double kSample_s = 1.0;  // the roll-outs' step: a 200 m chord cuts 5 m into R = 1 km
}  // namespace

FormUpGuide::FormUpGuide(const ControllerParams& params, FormationOffset slot,
                         FormUpGuideParams guide)
    : params_(params), slot_(slot), guide_(guide) {
  samples_ = std::clamp(static_cast<int>(guide_.horizon_s / kSample_s), 1, kMaxSamples - 1);
  lag_share_sample_ = 1 - std::exp(-kSample_s / params_.vehicle.speed_lag_s);
  lag_share_step_ = 1 - std::exp(-params_.dt_s / params_.vehicle.speed_lag_s);
}

FormUpGuide::Manoeuvre FormUpGuide::manoeuvre(int index, double slot_speed_mps) const {
  // index = side * 31 + k; k = 0: pursuit from now; else a hold of {4, 10} s at a roll of
  // {-30, -15, 0, 15, 30} deg of the bound and a speed of {min, the slot's, max}.
  const int side = index / (kManoeuvres / 2);
  const int k = index % (kManoeuvres / 2);
  if (k == 0) return {0.0, 0.0, slot_speed_mps, side};
  const int j = k - 1;
  static constexpr double kHold_s[2] = {4, 10};
  static constexpr double kRollShare[5] = {-1, -0.5, 0, 0.5, 1};
  const double speeds[3] = {params_.bounds.speed_min_mps, slot_speed_mps,
                            params_.bounds.speed_max_mps};
  return {kHold_s[j / 15], kRollShare[(j / 3) % 5] * params_.bounds.roll_max_rad, speeds[j % 3],
          side};
}

FormUpGuide::SlotSample FormUpGuide::slotAt(double t_s) const {
  // The reference point flown on at its present turn rate (closed form, as (2.2)), then (2.4).
  ReferencePoint r = reference_;
  advanceReference(r, reference_.turn_rate_radps, t_s);
  const SlotMotion m = slotMotion(r, slot_, params_.vehicle.gravity_mps2);
  return {slotPosition(r, slot_), m.heading_rad, m.speed_mps};
}

InputVector FormUpGuide::command(const Manoeuvre& m, double t_s, const Kinematic& q,
                                 const SlotSample& slot_at_t,
                                 const std::vector<Obstacle>& obstacles) const {
  const InputBounds& b = params_.bounds;
  if (t_s < m.hold_s) return InputVector(m.speed_mps, m.roll_rad);
  const Position& slot = slot_at_t.p;
  const double hs = slot_at_t.heading_rad, vs = slot_at_t.speed_mps;
  const Position p(q.x, q.y), f(std::sin(hs), std::cos(hs));
  const Position gap = slot - p;
  const double dist = gap.norm();
  // Aim at where the slot will be when a UAV at full speed could be there (capped), or, close
  // in, a little ahead of the slot, so that the UAV arrives along the formation's heading.
  const double lead_s = dist < 300 ? 3.0 : std::min(dist / b.speed_max_mps, 30.0);
  const Position aim = slot + vs * lead_s * f;
  const Position to_aim = aim - p;
  const double reach = to_aim.norm();
  double bearing = std::atan2(to_aim.x(), to_aim.y());
  // The first obstacle (grown by the margin and the buffer) on the way to the aim: fly the
  // tangent to it on the manoeuvre's side.
  double first = std::numeric_limits<double>::infinity();
  for (const Obstacle& ob : obstacles) {
    if (m.side < 0) break;
    const double grown = ob.radius_m + params_.safety.obstacle_margin_m + guide_.buffer_m;
    const Position rel = ob.centre() - p;
    const double d = rel.norm();
    const double proj = reach > 1e-9 ? rel.dot(to_aim) / reach : 0.0;
    const double perp = reach > 1e-9 ? std::abs(rel.x() * to_aim.y() - rel.y() * to_aim.x()) / reach : d;
    const bool blocks = d < grown || (proj > 0 && proj < reach + grown && perp < grown);
    if (!blocks || proj >= first) continue;
    first = proj;
    const double off = d > grown ? std::asin(grown / d) : 0.5 * M_PI + 0.35;
    const double centre_bearing = std::atan2(rel.x(), rel.y());
    bearing = m.side == 0 ? centre_bearing - off : centre_bearing + off;
  }
  const double rate = guide_.heading_gain_ps * wrapAngle(bearing - q.psi);
  const double roll = std::clamp(std::atan(q.v * rate / params_.vehicle.gravity_mps2),
                                 -b.roll_max_rad, b.roll_max_rad);
  const double speed =
      std::clamp(vs + guide_.speed_gain_ps * gap.dot(f), b.speed_min_mps, b.speed_max_mps);
  return InputVector(speed, roll);
}

FormUpGuide::Kinematic FormUpGuide::advance(const Kinematic& q, const InputVector& cmd,
                                            double h_s, double lag_share) const {
  return advanceKinematic(q, cmd, h_s, lag_share, params_.vehicle.gravity_mps2);
}

double FormUpGuide::rollOut(const Manoeuvre& m, const Kinematic& q0,
                            const std::vector<Obstacle>& obstacles, double& arrival_s,
                            double& clearance_m) const {
  // Score: the arrival time at the slot; never arriving counts the horizon and the gap left at
  // the speed margin; a manoeuvre that cuts into the margin (plus keep_out_m) counts 1000 s more.
  constexpr double h = kSample_s;
  Kinematic q = q0;
  clearance_m = std::numeric_limits<double>::infinity();
  double gap_m = 0, slot_speed = 0;
  arrival_s = -1;
  bool traffic = false;
  for (int i = 1; i <= samples_; ++i) {
    q = advance(q, command(m, (i - 1) * h, q, slot_samples_[i - 1], obstacles), h, lag_share_sample_);
    if (i <= traffic_samples_)
      for (int j = 0; j < num_traffic_ && !traffic; ++j)
        traffic = std::hypot(q.x - traffic_[j][i].x(), q.y - traffic_[j][i].y()) < guide_.traffic_m;
    for (const Obstacle& ob : obstacles)
      clearance_m = std::min(clearance_m, std::hypot(q.x - ob.x_m, q.y - ob.y_m) - ob.radius_m -
                                              params_.safety.obstacle_margin_m);
    slot_speed = slot_samples_[i].speed_mps;
    gap_m = std::hypot(slot_samples_[i].p.x() - q.x, slot_samples_[i].p.y() - q.y);
    if (gap_m < guide_.arrive_m) {
      arrival_s = i * h;
      break;
    }
  }
  double score = arrival_s >= 0 ? arrival_s
                                : guide_.horizon_s +
                                      gap_m / std::max(params_.bounds.speed_max_mps - slot_speed, 10.0);
  if (clearance_m < guide_.keep_out_m) score += 1000 + (guide_.keep_out_m - clearance_m);
  if (traffic) score += guide_.traffic_penalty_s;
  return score;
}

void FormUpGuide::sampleNeighbours(const GuideNeighbour* neighbours, int num_neighbours) {
  // The nearest kMaxGuideNeighbours at k, each at every second up to traffic_s: its plan, then
  // straight on at the velocity of its last step.
  traffic_samples_ = std::min(kTrafficSamples - 1, static_cast<int>(guide_.traffic_s / kSample_s));
  std::array<int, kMaxGuideNeighbours> chosen{};
  std::array<double, kMaxGuideNeighbours> dist{};
  num_traffic_ = 0;
  for (int j = 0; j < num_neighbours; ++j) {
    const GuideNeighbour& nb = neighbours[j];
    if (nb.plan == nullptr || nb.steps < 1) continue;
    const double d = ((*nb.plan)[0] - own_position_).norm();
    int at = num_traffic_ < kMaxGuideNeighbours ? num_traffic_++ : kMaxGuideNeighbours;
    if (at == kMaxGuideNeighbours) {
      if (d >= dist[kMaxGuideNeighbours - 1]) continue;
      at = kMaxGuideNeighbours - 1;
    }
    for (; at > 0 && dist[at - 1] > d; --at) {
      dist[at] = dist[at - 1];
      chosen[at] = chosen[at - 1];
    }
    dist[at] = d;
    chosen[at] = j;
  }
  const double per_step = kSample_s / params_.dt_s;
  for (int n = 0; n < num_traffic_; ++n) {
    const GuideNeighbour& nb = neighbours[chosen[n]];
    const PositionTrajectory& plan = *nb.plan;
    const Position last = plan[nb.steps], step = plan[nb.steps] - plan[nb.steps - 1];
    for (int i = 0; i <= traffic_samples_; ++i) {
      const double f = i * per_step;
      const int s = static_cast<int>(f);
      traffic_[n][i] = s <= nb.steps ? plan[s] : Position(last + (f - nb.steps) * step);
    }
  }
}

const FormUpPlan& FormUpGuide::plan(const StateVector& state, const ReferencePoint& reference,
                                    const std::vector<Obstacle>& obstacles,
                                    const GuideNeighbour* neighbours, int num_neighbours,
                                    double flown_s) {
  reference_ = reference;
  slot_samples_[0] = slotAt(0);
  const double slot_speed = slot_samples_[0].speed_mps;
  const double dist = (slot_samples_[0].p - state.head<2>()).norm();
  engaged_ = engaged_ ? dist > guide_.release_m : dist > guide_.engage_m;
  if (engaged_)
    for (int i = 1; i <= samples_; ++i) slot_samples_[i] = slotAt(i * kSample_s);
  const Kinematic q0{state[kX], state[kY], state[kHeading], state[kSpeed]};
  own_position_ = state.head<2>();
  num_traffic_ = 0;
  traffic_samples_ = 0;
  if (engaged_) {
    double arrival = 0, clearance = 0;
    rollOut({0.0, 0.0, slot_speed, -1}, q0, obstacles, arrival, clearance);
    if (clearance < guide_.buffer_m) hold_steps_ = static_cast<int>(guide_.hold_s / params_.dt_s);
    else if (hold_steps_ > 0) --hold_steps_;
  } else {
    hold_steps_ = 0;
  }
  plan_.active = engaged_ && hold_steps_ > 0 && flown_s >= guide_.start_after_s;
  if (!plan_.active) return plan_;
  sampleNeighbours(neighbours, num_neighbours);

  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kManoeuvres; ++i) {
    double arrival = 0, clearance = 0;
    const double score = rollOut(manoeuvre(i, slot_speed), q0, obstacles, arrival, clearance);
    if (score < best) {
      best = score;
      plan_.manoeuvre = i;
      plan_.arrival_s = arrival >= 0 ? arrival : score;
      plan_.clearance_m = clearance;
    }
  }
  // The chosen manoeuvre on the NMPC's grid, and where it is 10 s on.
  const Manoeuvre m = manoeuvre(plan_.manoeuvre, slot_speed);
  const double dt = params_.dt_s;
  Kinematic q = q0;
  for (int s = 0; s <= params_.horizon; ++s) {
    plan_.desired[s] = {q.x, q.y, q.psi, q.v};
    if (s == params_.horizon) break;
    const InputVector cmd = command(m, s * dt, q, slotAt(s * dt), obstacles);
    plan_.desired_input[s] = cmd;
    q = advance(q, cmd, dt, lag_share_step_);
  }
  for (double t = params_.horizon * dt; t < 10.0; t += dt)
    q = advance(q, command(m, t, q, slotAt(t), obstacles), dt, lag_share_step_);
  plan_.aim = Position(q.x, q.y);
  return plan_;
}

}  // namespace skein
