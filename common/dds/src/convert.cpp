#include "skein/dds/convert.hpp"

#include <cmath>
#include <cstring>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "skein/dds/topics.hpp"
#include "skein/params_table.hpp"

namespace skein::dds {

namespace {

constexpr double kCoordinateLimitM = 1e8;  // as checkPlan: farther is garbage, not a UAV
constexpr std::int64_t kMaxSteps = 100'000'000;

// Collects the first problem of a sample: "key: value (expected ...)".
class Check {
 public:
  explicit Check(std::string prefix) : prefix_(std::move(prefix)) {}
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  template <typename T>
  void that(bool good, const std::string& key, T value, const char* expected) {
    if (good || !error_.empty()) return;
    std::ostringstream os;
    os.precision(17);
    os << prefix_ << key << ": " << value << " (expected " << expected << ")";
    error_ = os.str();
  }
  void finite(const std::string& key, double v) { that(std::isfinite(v), key, v, "finite"); }
  void coordinate(const std::string& key, double v) {
    that(std::isfinite(v) && std::abs(v) <= kCoordinateLimitM, key, v, "finite, |.| <= 1e8 m");
  }
  void positive(const std::string& key, double v) {
    that(std::isfinite(v) && v > 0, key, v, "a positive number");
  }
  void size(const std::string& key, std::size_t n, std::size_t max) {
    that(n <= max, key + " length", n, ("at most " + std::to_string(max)).c_str());
  }

 private:
  std::string prefix_;
  std::string error_;
};

template <std::size_t N>
void setString(eprosima::fastrtps::fixed_string<N>& dst, const std::string& src) {
  dst = src.substr(0, N).c_str();
}

void checkState(Check& c, const std::string& key, const msg::UavState& s) {
  c.coordinate(key + ".x_m", s.x_m());
  c.coordinate(key + ".y_m", s.y_m());
  c.that(std::isfinite(s.heading_rad()) && std::abs(s.heading_rad()) <= 1e3, key + ".heading_rad",
         s.heading_rad(), "finite, |.| <= 1000 rad");
  c.that(std::isfinite(s.speed_mps()) && s.speed_mps() > 0 && s.speed_mps() < 1000,
         key + ".speed_mps", s.speed_mps(), "in (0, 1000) m/s");
  c.that(std::isfinite(s.roll_rad()) && std::abs(s.roll_rad()) < kPi / 2, key + ".roll_rad",
         s.roll_rad(), "in (-pi/2, pi/2)");
}

msg::UavState toState(const VehicleState& s) {
  msg::UavState m;
  m.x_m(s.x_m);
  m.y_m(s.y_m);
  m.heading_rad(s.heading_rad);
  m.speed_mps(s.speed_mps);
  m.roll_rad(s.roll_rad);
  return m;
}

VehicleState fromState(const msg::UavState& m) {
  VehicleState s;
  s.x_m = m.x_m();
  s.y_m = m.y_m();
  s.heading_rad = m.heading_rad();
  s.speed_mps = m.speed_mps();
  s.roll_rad = m.roll_rad();
  return s;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Enumerations travel as their enumerator's number.
template <typename T>
auto toWire(T v) {
  if constexpr (std::is_enum_v<T>) return static_cast<std::int32_t>(v);
  else return v;
}

}  // namespace

// The IDL mirrors ControllerParams group by group and member by member, under the same names.
msg::ControllerParams toController(const ControllerParams& p) {
  msg::ControllerParams m;
#define SKEIN_TO_MSG_G(group, member, ...) m.group().member(toWire(p.group.member));
#define SKEIN_TO_MSG_T(member, ...) m.member(toWire(p.member));
  SKEIN_CONTROLLER_PARAMETERS(SKEIN_TO_MSG_G, SKEIN_TO_MSG_T)
#undef SKEIN_TO_MSG_G
#undef SKEIN_TO_MSG_T
  return m;
}

ControllerParams fromController(const msg::ControllerParams& m) {
  ControllerParams p;
#define SKEIN_FROM_MSG_G(group, member, ...) \
  p.group.member = static_cast<decltype(p.group.member)>(m.group().member());
#define SKEIN_FROM_MSG_T(member, ...) p.member = static_cast<decltype(p.member)>(m.member());
  SKEIN_CONTROLLER_PARAMETERS(SKEIN_FROM_MSG_G, SKEIN_FROM_MSG_T)
#undef SKEIN_FROM_MSG_G
#undef SKEIN_FROM_MSG_T
  return p;
}

const UavSpec* MissionInfo::find(int id) const {
  for (const UavSpec& u : uavs)
    if (u.id == id) return &u;
  return nullptr;
}

std::string MissionInfo::rosterText() const {
  std::string s;
  for (const UavSpec& u : uavs) {
    if (!s.empty()) s += ", ";
    s += std::to_string(u.id);
  }
  return s;
}

msg::Mission toMission(const Scenario& sc, const RunSettings& run) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument(sc.source_file + ": " + what);
  };
  if (sc.uavs.empty() || sc.uavs.size() > static_cast<std::size_t>(msg::MAX_UAVS))
    fail("uavs: " + std::to_string(sc.uavs.size()) + " UAVs (the DDS mission holds 1 .. " +
         std::to_string(msg::MAX_UAVS) + ")");
  if (sc.reference.turns.size() > static_cast<std::size_t>(msg::MAX_TURN_SEGMENTS))
    fail("reference.turns: " + std::to_string(sc.reference.turns.size()) +
         " segments (the DDS mission holds at most " + std::to_string(msg::MAX_TURN_SEGMENTS) + ")");
  if (sc.obstacles.size() > static_cast<std::size_t>(msg::MAX_OBSTACLES))
    fail("obstacles: " + std::to_string(sc.obstacles.size()) +
         " obstacles (the DDS obstacle map holds at most " + std::to_string(msg::MAX_OBSTACLES) + ")");
  if (sc.controller.horizon != sc.horizon || !sameBits(sc.controller.dt_s, sc.dt_s))
    fail("controller horizon/dt_s differ from the top-level horizon/dt_s");
  if (run.run_id == 0) throw std::invalid_argument("run_id must not be 0");

  msg::Mission m;
  m.run_id(run.run_id);
  setString(m.mission_id(), run.mission_id);
  setString(m.scenario(), sc.name);
  m.steps(sc.steps());
  m.clock_mode(run.realtime ? msg::REALTIME : msg::LOCKSTEP);
  m.time_scale(run.time_scale);
  m.start_time_ns(run.start_time_ns);
  m.plan_timeout_s(run.plan_timeout_s);
  m.heartbeat_timeout_s(run.heartbeat_timeout_s);
  m.formation_tolerance_m(sc.formation_tolerance_m);
  m.controller(toController(sc.controller));
  auto& ref = m.reference();
  ref.x_m(sc.reference.x_m);
  ref.y_m(sc.reference.y_m);
  ref.heading_rad(sc.reference.heading_rad);
  ref.speed_mps(sc.reference.speed_mps);
  for (const TurnSegment& t : sc.reference.turns) {
    msg::TurnSegment s;
    s.from_s(t.from_s);
    s.to_s(t.to_s);
    s.rate_radps(t.rate_radps);
    ref.turns().push_back(s);
  }
  for (const UavSpec& u : sc.uavs) {
    msg::UavSlot s;
    s.id(u.id);
    s.right_m(u.offset.right_m);
    s.forward_m(u.offset.forward_m);
    s.initial(toState(u.initial));
    m.uavs().push_back(s);
  }
  m.obstacle_revision(run.obstacle_revision);
  m.delay().min_steps(run.delay.min_steps);
  m.delay().max_steps(run.delay.max_steps);
  m.delay().drop_probability(run.delay.drop_probability);
  m.delay().seed(run.delay.seed);
  m.delay_seed_override(run.delay_seed_override);
  setString(m.qos_profile(), run.qos_profile);
  if (run.plan_exchange == PlanExchange::kRelayed && run.realtime)
    throw std::invalid_argument("plan exchange 'relayed' needs the lockstep clock (the ground station's ticks carry the plans)");
  m.plan_exchange(run.plan_exchange == PlanExchange::kRelayed ? msg::PLANS_RELAYED : msg::PLANS_DIRECT);
  return m;
}

std::string fromMission(const msg::Mission& m, MissionInfo& out) {
  Check c("mission.");
  c.that(m.run_id() != 0, "run_id", m.run_id(), "non-zero");
  c.that(m.steps() >= 1 && m.steps() <= kMaxSteps, "steps", m.steps(), "in [1, 1e8]");
  const auto clock = static_cast<std::uint32_t>(m.clock_mode());
  c.that(clock <= 1, "clock_mode", clock, "LOCKSTEP or REALTIME");
  const auto exchange = static_cast<std::uint32_t>(m.plan_exchange());
  c.that(exchange <= 1, "plan_exchange", exchange, "PLANS_DIRECT or PLANS_RELAYED");
  c.that(m.plan_exchange() != msg::PLANS_RELAYED || m.clock_mode() == msg::LOCKSTEP, "plan_exchange",
         exchange, "PLANS_DIRECT with the REALTIME clock (relayed plans ride on the lockstep ticks)");
  c.that(std::isfinite(m.time_scale()) && m.time_scale() > 0 && m.time_scale() <= 1e4,
         "time_scale", m.time_scale(), "in (0, 1e4]");
  c.that(m.start_time_ns() >= 0, "start_time_ns", m.start_time_ns(), ">= 0");
  c.that(std::isfinite(m.plan_timeout_s()) && m.plan_timeout_s() > 0 && m.plan_timeout_s() <= 3600,
         "plan_timeout_s", m.plan_timeout_s(), "in (0, 3600]");
  c.that(std::isfinite(m.heartbeat_timeout_s()) && m.heartbeat_timeout_s() >= 0.5 &&
             m.heartbeat_timeout_s() <= 3600,
         "heartbeat_timeout_s", m.heartbeat_timeout_s(), "in [0.5, 3600]");
  c.positive("formation_tolerance_m", m.formation_tolerance_m());
  c.that(m.controller().avoidance() == static_cast<std::int32_t>(AvoidanceMode::kSafe) ||
             m.controller().avoidance() == static_cast<std::int32_t>(AvoidanceMode::kPaper),
         "controller.avoidance", m.controller().avoidance(), "0 (safe) or 1 (paper)");
  c.that(m.controller().solver().backend() == static_cast<std::int32_t>(SolverBackend::kSlsqp) ||
             m.controller().solver().backend() == static_cast<std::int32_t>(SolverBackend::kIpopt) ||
             m.controller().solver().backend() == static_cast<std::int32_t>(SolverBackend::kNlopt),
         "controller.solver.backend", m.controller().solver().backend(),
         "0 (SLSQP), 1 (IPOPT) or 2 (libnlopt SLSQP)");
  const ControllerParams params = fromController(m.controller());
  if (c.ok()) {
    const std::string bad = validate(params);
    if (!bad.empty()) return "mission.controller: " + bad;
  }
  const auto& ref = m.reference();
  c.coordinate("reference.x_m", ref.x_m());
  c.coordinate("reference.y_m", ref.y_m());
  c.that(std::isfinite(ref.heading_rad()) && std::abs(ref.heading_rad()) <= 1e3,
         "reference.heading_rad", ref.heading_rad(), "finite, |.| <= 1000 rad");
  c.that(std::isfinite(ref.speed_mps()) && ref.speed_mps() > 0 && ref.speed_mps() < 1000,
         "reference.speed_mps", ref.speed_mps(), "in (0, 1000) m/s");
  c.size("reference.turns", ref.turns().size(), msg::MAX_TURN_SEGMENTS);
  for (std::size_t i = 0; c.ok() && i < ref.turns().size(); ++i) {
    const auto& t = ref.turns()[i];
    const std::string key = "reference.turns[" + std::to_string(i) + "]";
    c.that(std::isfinite(t.from_s()) && t.from_s() >= 0, key + ".from_s", t.from_s(), "finite, >= 0");
    c.that(std::isfinite(t.to_s()) && t.to_s() > t.from_s(), key + ".to_s", t.to_s(), "finite, > from_s");
    c.that(std::isfinite(t.rate_radps()) && std::abs(t.rate_radps()) <= 10, key + ".rate_radps",
           t.rate_radps(), "finite, |.| <= 10 rad/s");
  }
  c.that(!m.uavs().empty(), "uavs length", m.uavs().size(), "at least 1");
  c.size("uavs", m.uavs().size(), msg::MAX_UAVS);
  std::set<int> ids;
  for (std::size_t i = 0; c.ok() && i < m.uavs().size(); ++i) {
    const auto& u = m.uavs()[i];
    const std::string key = "uavs[" + std::to_string(i) + "]";
    c.that(u.id() >= 0, key + ".id", u.id(), ">= 0");
    c.that(ids.insert(u.id()).second, key + ".id", u.id(), "unique");
    c.that(std::isfinite(u.right_m()) && std::abs(u.right_m()) <= 1e6, key + ".right_m", u.right_m(),
           "finite, |.| <= 1e6 m");
    c.that(std::isfinite(u.forward_m()) && std::abs(u.forward_m()) <= 1e6, key + ".forward_m",
           u.forward_m(), "finite, |.| <= 1e6 m");
    checkState(c, key + ".initial", u.initial());
  }
  const auto& d = m.delay();
  c.that(d.min_steps() >= 0 && d.min_steps() <= kMaxDelaySteps, "delay.min_steps", d.min_steps(),
         ("in [0, " + std::to_string(kMaxDelaySteps) + "]").c_str());
  c.that(d.max_steps() >= d.min_steps() && d.max_steps() <= kMaxDelaySteps, "delay.max_steps",
         d.max_steps(), ("in [min_steps, " + std::to_string(kMaxDelaySteps) + "]").c_str());
  c.that(std::isfinite(d.drop_probability()) && d.drop_probability() >= 0 &&
             d.drop_probability() <= 1,
         "delay.drop_probability", d.drop_probability(), "in [0, 1]");
  if (!c.ok()) return c.error();

  MissionInfo info;
  info.run.run_id = m.run_id();
  info.run.mission_id = m.mission_id().to_string();
  info.run.realtime = m.clock_mode() == msg::REALTIME;
  info.run.time_scale = m.time_scale();
  info.run.start_time_ns = m.start_time_ns();
  info.run.plan_timeout_s = m.plan_timeout_s();
  info.run.heartbeat_timeout_s = m.heartbeat_timeout_s();
  info.run.obstacle_revision = m.obstacle_revision();
  info.run.delay.min_steps = d.min_steps();
  info.run.delay.max_steps = d.max_steps();
  info.run.delay.drop_probability = d.drop_probability();
  info.run.delay.seed = d.seed();
  info.run.delay_seed_override = m.delay_seed_override();
  info.run.qos_profile = m.qos_profile().to_string();
  info.run.plan_exchange = m.plan_exchange() == msg::PLANS_RELAYED ? PlanExchange::kRelayed : PlanExchange::kDirect;
  info.scenario = m.scenario().to_string();
  info.steps = m.steps();
  info.formation_tolerance_m = m.formation_tolerance_m();
  info.controller = params;
  info.reference.x_m = ref.x_m();
  info.reference.y_m = ref.y_m();
  info.reference.heading_rad = ref.heading_rad();
  info.reference.speed_mps = ref.speed_mps();
  for (const auto& t : ref.turns()) info.reference.turns.push_back({t.from_s(), t.to_s(), t.rate_radps()});
  for (const auto& u : m.uavs()) {
    UavSpec s;
    s.id = u.id();
    s.offset.right_m = u.right_m();
    s.offset.forward_m = u.forward_m();
    s.initial = fromState(u.initial());
    info.uavs.push_back(s);
  }
  out = std::move(info);
  return {};
}

msg::ReferenceWindow toReferenceWindow(std::uint64_t run_id, std::int64_t step,
                                       const std::vector<ReferencePoint>& window) {
  if (window.size() > static_cast<std::size_t>(msg::MAX_HORIZON))
    throw std::invalid_argument("reference window of " + std::to_string(window.size()) +
                                " points (at most " + std::to_string(msg::MAX_HORIZON) + ")");
  msg::ReferenceWindow m;
  m.run_id(run_id);
  m.step(step);
  for (const ReferencePoint& r : window) {
    msg::ReferencePoint p;
    p.x_m(r.x_m);
    p.y_m(r.y_m);
    p.heading_rad(r.heading_rad);
    p.speed_mps(r.speed_mps);
    p.turn_rate_radps(r.turn_rate_radps);
    m.points().push_back(p);
  }
  return m;
}

std::string fromReferenceWindow(const msg::ReferenceWindow& m, int horizon,
                                std::vector<ReferencePoint>& out) {
  Check c("reference window: ");
  c.that(m.step() >= 0, "step", m.step(), ">= 0");
  c.that(m.points().size() == static_cast<std::size_t>(horizon) + 1, "points length",
         m.points().size(), ("horizon + 1 = " + std::to_string(horizon + 1)).c_str());
  for (std::size_t i = 0; c.ok() && i < m.points().size(); ++i) {
    const auto& p = m.points()[i];
    const std::string key = "points[" + std::to_string(i) + "]";
    c.coordinate(key + ".x_m", p.x_m());
    c.coordinate(key + ".y_m", p.y_m());
    c.that(std::isfinite(p.heading_rad()) && std::abs(p.heading_rad()) <= 1e6, key + ".heading_rad",
           p.heading_rad(), "finite");
    c.that(std::isfinite(p.speed_mps()) && p.speed_mps() > 0 && p.speed_mps() < 1000,
           key + ".speed_mps", p.speed_mps(), "in (0, 1000) m/s");
    c.that(std::isfinite(p.turn_rate_radps()) && std::abs(p.turn_rate_radps()) <= 10,
           key + ".turn_rate_radps", p.turn_rate_radps(), "finite, |.| <= 10 rad/s");
  }
  if (!c.ok()) return c.error();
  out.clear();
  for (const auto& p : m.points())
    out.push_back({p.x_m(), p.y_m(), p.heading_rad(), p.speed_mps(), p.turn_rate_radps()});
  return {};
}

msg::ObstacleMap toObstacleMap(std::uint64_t run_id, std::uint32_t revision,
                               const std::vector<Obstacle>& obstacles) {
  if (obstacles.size() > static_cast<std::size_t>(msg::MAX_OBSTACLES))
    throw std::invalid_argument("obstacle map of " + std::to_string(obstacles.size()) +
                                " obstacles (at most " + std::to_string(msg::MAX_OBSTACLES) + ")");
  msg::ObstacleMap m;
  m.run_id(run_id);
  m.revision(revision);
  for (const Obstacle& o : obstacles) {
    msg::Obstacle mo;
    mo.x_m(o.x_m);
    mo.y_m(o.y_m);
    mo.radius_m(o.radius_m);
    m.obstacles().push_back(mo);
  }
  return m;
}

std::string fromObstacleMap(const msg::ObstacleMap& m, std::vector<Obstacle>& out) {
  Check c("obstacle map: ");
  c.size("obstacles", m.obstacles().size(), msg::MAX_OBSTACLES);
  for (std::size_t i = 0; c.ok() && i < m.obstacles().size(); ++i) {
    const auto& o = m.obstacles()[i];
    const std::string key = "obstacles[" + std::to_string(i) + "]";
    c.coordinate(key + ".x_m", o.x_m());
    c.coordinate(key + ".y_m", o.y_m());
    c.that(std::isfinite(o.radius_m()) && o.radius_m() > 0 && o.radius_m() <= 1e7, key + ".radius_m",
           o.radius_m(), "in (0, 1e7] m");
  }
  if (!c.ok()) return c.error();
  out.clear();
  for (const auto& o : m.obstacles()) out.push_back({o.x_m(), o.y_m(), o.radius_m()});
  return {};
}

const char* planExchangeName(PlanExchange e) { return e == PlanExchange::kRelayed ? "relayed" : "direct"; }

msg::UavPlan toPlan(std::uint64_t run_id, const NeighbourPlan& plan, std::int64_t sent_ns) {
  if (plan.horizon < 1 || plan.horizon > kMaxLookahead)
    throw std::invalid_argument("plan horizon " + std::to_string(plan.horizon));
  msg::UavPlan m;
  m.id(plan.id);
  m.run_id(run_id);
  m.step(plan.step);
  for (int s = 0; s <= plan.horizon; ++s) {
    msg::Position2 p;
    p.x_m(plan.positions[s].x());
    p.y_m(plan.positions[s].y());
    m.positions().push_back(p);
  }
  m.distance_error_m(plan.distance_error_m);
  m.obstacle_active(plan.obstacle_active);
  m.sent_ns(sent_ns);
  return m;
}

std::string fromPlan(const msg::UavPlan& m, int horizon, NeighbourPlan& out) {
  if (m.positions().size() != static_cast<std::size_t>(horizon) + 1)
    return "plan of UAV " + std::to_string(m.id()) + ": positions length " +
           std::to_string(m.positions().size()) + " (expected horizon + 1 = " +
           std::to_string(horizon + 1) + ")";
  NeighbourPlan p;
  p.id = m.id();
  p.step = m.step();
  p.horizon = horizon;
  for (int s = 0; s <= horizon; ++s)
    p.positions[s] = Position(m.positions()[s].x_m(), m.positions()[s].y_m());
  p.distance_error_m = m.distance_error_m();
  p.obstacle_active = m.obstacle_active();
  const std::string bad = checkPlan(p, horizon);
  if (!bad.empty()) return "plan of UAV " + std::to_string(m.id()) + " step " + std::to_string(m.step()) + ": " + bad;
  out = p;
  return {};
}

msg::UavTelemetry toTelemetry(std::uint64_t run_id, const StepRecord& r, const AgentCounters& c,
                              const NeighbourPlan& plan) {
  // The relayed plan takes id, step and distance error from the record: they must be the plan's,
  // or a relayed plan would differ from the direct one. Its obstacle mode travels on its own
  // (plan_obstacle_active): in safe mode it is the plan's "hemmed in" flag, not the record's.
  if (plan.id != r.id || plan.step != r.step || !sameBits(plan.distance_error_m, r.distance_error_m))
    throw std::invalid_argument("telemetry of UAV " + std::to_string(r.id) + " step " + std::to_string(r.step) +
                                ": the plan (UAV " + std::to_string(plan.id) + " step " +
                                std::to_string(plan.step) + ") is not the one made at this step");
  msg::UavTelemetry m;
  m.id(r.id);
  m.run_id(run_id);
  m.step(r.step);
  m.t_s(r.t_s);
  m.state(toState(r.state));
  m.cmd_speed_mps(r.command(kCmdSpeed));
  m.cmd_roll_rad(r.command(kCmdRoll));
  m.desired_x_m(r.desired_position.x());
  m.desired_y_m(r.desired_position.y());
  m.desired_heading_rad(r.desired_heading_rad);
  m.distance_error_m(r.distance_error_m);
  m.priority_rank(r.priority_rank);
  m.obstacle_active(r.obstacle_active);
  // The IDL bound is MAX_UAVS; the core never produces more (kMaxNeighbours = 64).
  for (std::size_t i = 0; i < r.avoiding_ids.size() && i < static_cast<std::size_t>(msg::MAX_UAVS); ++i)
    m.avoiding_ids().push_back(r.avoiding_ids[i]);
  for (std::size_t i = 0; i < r.plan_ages_steps.size() && i < static_cast<std::size_t>(msg::MAX_UAVS); ++i)
    m.plan_ages_steps().push_back(r.plan_ages_steps[i]);
  m.solve_us(r.solve_us);
  m.iterations(r.iterations);
  m.solver_status(static_cast<std::int32_t>(r.solver_status));
  m.fallback_used(r.fallback_used);
  m.cost(r.cost);
  m.safety_rows(r.safety_rows);
  m.safety_violation_m(r.safety_violation_m);
  m.safety_fallback(r.safety_fallback);
  m.plan_obstacle_active(plan.obstacle_active);
  m.plan_positions(toPlan(run_id, plan).positions());  // checks the horizon too
  m.solver_failures(c.solver_failures);
  m.invalid_samples(c.invalid_samples);
  m.dropped_plans(c.dropped_plans);
  m.missing_plans(c.missing_plans);
  m.late_steps(c.late_steps);
  m.local_references(c.local_references);
  return m;
}

std::string fromTelemetry(const msg::UavTelemetry& m, std::int64_t steps, StepRecord& out,
                          AgentCounters& counters) {
  Check c("telemetry of UAV " + std::to_string(m.id()) + ": ");
  c.that(m.step() >= 0 && m.step() < steps, "step", m.step(),
         ("in [0, " + std::to_string(steps) + ")").c_str());
  c.that(std::isfinite(m.t_s()) && m.t_s() >= 0, "t_s", m.t_s(), "finite, >= 0");
  checkState(c, "state", m.state());
  c.that(std::isfinite(m.cmd_speed_mps()) && m.cmd_speed_mps() > 0 && m.cmd_speed_mps() < 1000,
         "cmd_speed_mps", m.cmd_speed_mps(), "in (0, 1000) m/s");
  c.that(std::isfinite(m.cmd_roll_rad()) && std::abs(m.cmd_roll_rad()) < kPi / 2, "cmd_roll_rad",
         m.cmd_roll_rad(), "in (-pi/2, pi/2)");
  c.coordinate("desired_x_m", m.desired_x_m());
  c.coordinate("desired_y_m", m.desired_y_m());
  c.finite("desired_heading_rad", m.desired_heading_rad());
  c.that(std::isfinite(m.distance_error_m()) && m.distance_error_m() >= 0, "distance_error_m",
         m.distance_error_m(), "finite, >= 0");
  c.that(m.priority_rank() >= 1 && m.priority_rank() <= msg::MAX_UAVS + 1, "priority_rank",
         m.priority_rank(), "in [1, 65]");
  c.size("avoiding_ids", m.avoiding_ids().size(), msg::MAX_UAVS);
  c.size("plan_ages_steps", m.plan_ages_steps().size(), msg::MAX_UAVS);
  for (std::size_t i = 0; c.ok() && i < m.plan_ages_steps().size(); ++i)
    c.that(m.plan_ages_steps()[i] >= 1 && m.plan_ages_steps()[i] <= 1000,
           "plan_ages_steps[" + std::to_string(i) + "]", m.plan_ages_steps()[i], "in [1, 1000]");
  c.that(std::isfinite(m.solve_us()) && m.solve_us() >= 0, "solve_us", m.solve_us(), "finite, >= 0");
  c.that(m.iterations() >= 0, "iterations", m.iterations(), ">= 0");
  c.that(m.solver_status() >= 0 && m.solver_status() <= static_cast<int>(SolverStatus::kForcedFallback),
         "solver_status", m.solver_status(), "a skein::SolverStatus (0 .. 7)");
  c.finite("cost", m.cost());
  c.that(m.safety_rows() >= 0 && m.safety_rows() <= kMaxSafetyRows, "safety_rows", m.safety_rows(),
         ("in [0, " + std::to_string(kMaxSafetyRows) + "]").c_str());
  c.that(std::isfinite(m.safety_violation_m()) && m.safety_violation_m() >= 0, "safety_violation_m",
         m.safety_violation_m(), "finite, >= 0");
  if (!c.ok()) return c.error();

  StepRecord r;
  r.step = m.step();
  r.t_s = m.t_s();
  r.id = m.id();
  r.state = fromState(m.state());
  r.command << m.cmd_speed_mps(), m.cmd_roll_rad();
  r.desired_position = Position(m.desired_x_m(), m.desired_y_m());
  r.desired_heading_rad = m.desired_heading_rad();
  r.distance_error_m = m.distance_error_m();
  r.priority_rank = m.priority_rank();
  r.obstacle_active = m.obstacle_active();
  r.avoiding_ids.assign(m.avoiding_ids().begin(), m.avoiding_ids().end());
  r.plan_ages_steps.assign(m.plan_ages_steps().begin(), m.plan_ages_steps().end());
  r.solve_us = m.solve_us();
  r.iterations = m.iterations();
  r.solver_status = static_cast<SolverStatus>(m.solver_status());
  r.fallback_used = m.fallback_used();
  r.cost = m.cost();
  r.safety_rows = m.safety_rows();
  r.safety_violation_m = m.safety_violation_m();
  r.safety_fallback = m.safety_fallback();
  out = std::move(r);
  counters.solver_failures = m.solver_failures();
  counters.invalid_samples = m.invalid_samples();
  counters.dropped_plans = m.dropped_plans();
  counters.missing_plans = m.missing_plans();
  counters.late_steps = m.late_steps();
  counters.local_references = m.local_references();
  return {};
}

std::string planOfTelemetry(const msg::UavTelemetry& m, int horizon, std::int64_t sent_ns, msg::UavPlan& out) {
  msg::UavPlan p;
  p.id(m.id());
  p.run_id(m.run_id());
  p.step(m.step());
  p.positions(m.plan_positions());
  p.distance_error_m(m.distance_error_m());
  p.obstacle_active(m.plan_obstacle_active());
  p.sent_ns(sent_ns);
  NeighbourPlan checked;
  const std::string bad = fromPlan(p, horizon, checked);
  if (!bad.empty()) return "telemetry of UAV " + std::to_string(m.id()) + ": " + bad;
  out = std::move(p);
  return {};
}

std::string compareBitwise(const ControllerParams& a, const ControllerParams& b) {
  // Integers, booleans and enumerators are exact as doubles.
  for (const ParamSpec& s : kControllerParams)
    if (!sameBits(s.get(a), s.get(b))) return s.member;
  return {};
}

}  // namespace skein::dds
