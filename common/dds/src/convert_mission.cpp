// The mission and its controller parameters on the wire, both ways, and their bitwise comparison.
#include "skein/dds/convert.hpp"

#include <cmath>
#include <cstring>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "skein/dds/topics.hpp"
#include "skein/controller/params_table.hpp"
#include "convert_checks.hpp"

namespace skein::dds {

using namespace detail;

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

namespace {

// What a DDS mission cannot carry of the scenario and the run (std::invalid_argument).
void checkMissionFits(const Scenario& sc, const RunSettings& run) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument(sc.source_file + ": " + what);
  };
  if (sc.uavs.empty() || sc.uavs.size() > static_cast<std::size_t>(msg::MAX_UAVS))
    fail("uavs: " + std::to_string(sc.uavs.size()) + " UAVs (the DDS mission holds 1 .. " +
         std::to_string(msg::MAX_UAVS) + ")");
  for (int g = 0; g < sc.groups(); ++g) {
    const std::size_t turns = sc.referenceOf(g).turns.size();
    if (turns > static_cast<std::size_t>(msg::MAX_TURN_SEGMENTS))
      fail((g == 0 ? std::string("reference") : "groups[" + std::to_string(g - 1) + "].reference") +
           ".turns: " + std::to_string(turns) + " segments (the DDS mission holds at most " +
           std::to_string(msg::MAX_TURN_SEGMENTS) + ")");
  }
  if (sc.group_references.size() > static_cast<std::size_t>(msg::MAX_GROUP_REFERENCES))
    fail("groups: " + std::to_string(sc.group_references.size()) +
         " groups (the DDS mission holds at most " + std::to_string(msg::MAX_GROUP_REFERENCES) + ")");
  if (sc.obstacles.size() > static_cast<std::size_t>(msg::MAX_OBSTACLES))
    fail("obstacles: " + std::to_string(sc.obstacles.size()) +
         " obstacles (the DDS obstacle map holds at most " + std::to_string(msg::MAX_OBSTACLES) + ")");
  if (!sameBits(sc.controller.dt_s, sc.dt_s))
    fail("controller dt_s differs from the top-level dt_s");
  if (run.run_id == 0) throw std::invalid_argument("run_id must not be 0");
}

msg::ReferenceDefinition toReference(const ReferenceDefinition& r) {
  msg::ReferenceDefinition ref;
  ref.x_m(r.x_m);
  ref.y_m(r.y_m);
  ref.heading_rad(r.heading_rad);
  ref.speed_mps(r.speed_mps);
  for (const TurnSegment& t : r.turns) {
    msg::TurnSegment s;
    s.from_s(t.from_s);
    s.to_s(t.to_s);
    s.rate_radps(t.rate_radps);
    ref.turns().push_back(s);
  }
  return ref;
}

}  // namespace

msg::Mission toMission(const Scenario& sc, const RunSettings& run) {
  checkMissionFits(sc, run);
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
  m.reference(toReference(sc.reference));
  for (const ReferenceDefinition& r : sc.group_references) m.group_references().push_back(toReference(r));
  for (const UavSpec& u : sc.uavs) {
    msg::UavSlot s;
    s.id(u.id);
    s.group(u.group);
    s.right_m(u.offset.right_m);
    s.forward_m(u.offset.forward_m);
    s.initial(toState(u.initial));
    m.uavs().push_back(s);
  }
  m.obstacle_revision(run.obstacle_revision);
  m.delay(toDelayModel(run.delay));
  m.delay_seed_override(run.delay_seed_override);
  m.disturbance(toDisturbance(sc.disturbance));
  setString(m.qos_profile(), run.qos_profile);
  if (run.plan_exchange == PlanExchange::kRelayed && run.realtime)
    throw std::invalid_argument("plan exchange 'relayed' needs the lockstep clock (the ground station's ticks carry the plans)");
  m.plan_exchange(run.plan_exchange == PlanExchange::kRelayed ? msg::PLANS_RELAYED : msg::PLANS_DIRECT);
  return m;
}

namespace {

// The run's settings and clock (fromMission's first checks).
void checkRun(Check& c, const msg::Mission& m) {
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
}

// The controller's enumerators, before its values are read.
void checkControllerEnums(Check& c, const msg::Mission& m) {
  c.that(m.controller().avoidance() == static_cast<std::int32_t>(AvoidanceMode::kSafe) ||
             m.controller().avoidance() == static_cast<std::int32_t>(AvoidanceMode::kPaper),
         "controller.avoidance", m.controller().avoidance(), "0 (safe) or 1 (paper)");
  c.that(m.controller().solver().backend() == static_cast<std::int32_t>(SolverBackend::kSlsqp) ||
             m.controller().solver().backend() == static_cast<std::int32_t>(SolverBackend::kIpopt) ||
             m.controller().solver().backend() == static_cast<std::int32_t>(SolverBackend::kNlopt),
         "controller.solver.backend", m.controller().solver().backend(),
         "0 (SLSQP), 1 (IPOPT) or 2 (libnlopt SLSQP)");
}

void checkReference(Check& c, const msg::ReferenceDefinition& ref, const std::string& name) {
  c.coordinate(name + ".x_m", ref.x_m());
  c.coordinate(name + ".y_m", ref.y_m());
  c.that(std::isfinite(ref.heading_rad()) && std::abs(ref.heading_rad()) <= 1e3,
         name + ".heading_rad", ref.heading_rad(), "finite, |.| <= 1000 rad");
  c.speed(name + ".speed_mps", ref.speed_mps());
  c.size(name + ".turns", ref.turns().size(), msg::MAX_TURN_SEGMENTS);
  for (std::size_t i = 0; c.ok() && i < ref.turns().size(); ++i) {
    const auto& t = ref.turns()[i];
    const std::string key = name + ".turns[" + std::to_string(i) + "]";
    c.that(std::isfinite(t.from_s()) && t.from_s() >= 0, key + ".from_s", t.from_s(), "finite, >= 0");
    c.that(std::isfinite(t.to_s()) && t.to_s() > t.from_s(), key + ".to_s", t.to_s(), "finite, > from_s");
    c.that(std::isfinite(t.rate_radps()) && std::abs(t.rate_radps()) <= 10, key + ".rate_radps",
           t.rate_radps(), "finite, |.| <= 10 rad/s");
  }
}

void checkUavs(Check& c, const msg::Mission& m) {
  c.that(!m.uavs().empty(), "uavs length", m.uavs().size(), "at least 1");
  c.size("uavs", m.uavs().size(), msg::MAX_UAVS);
  std::set<int> ids;
  for (std::size_t i = 0; c.ok() && i < m.uavs().size(); ++i) {
    const auto& u = m.uavs()[i];
    const std::string key = "uavs[" + std::to_string(i) + "]";
    c.that(u.id() >= 0, key + ".id", u.id(), ">= 0");
    c.that(ids.insert(u.id()).second, key + ".id", u.id(), "unique");
    c.that(u.group() >= 0 && u.group() <= static_cast<std::int32_t>(m.group_references().size()),
           key + ".group", u.group(), "in [0, group_references length]");
    c.that(std::isfinite(u.right_m()) && std::abs(u.right_m()) <= 1e6, key + ".right_m", u.right_m(),
           "finite, |.| <= 1e6 m");
    c.that(std::isfinite(u.forward_m()) && std::abs(u.forward_m()) <= 1e6, key + ".forward_m",
           u.forward_m(), "finite, |.| <= 1e6 m");
    checkState(c, key + ".initial", u.initial());
  }
}

RunSettings runOf(const msg::Mission& m) {
  RunSettings r;
  r.run_id = m.run_id();
  r.mission_id = m.mission_id().to_string();
  r.realtime = m.clock_mode() == msg::REALTIME;
  r.time_scale = m.time_scale();
  r.start_time_ns = m.start_time_ns();
  r.plan_timeout_s = m.plan_timeout_s();
  r.heartbeat_timeout_s = m.heartbeat_timeout_s();
  r.obstacle_revision = m.obstacle_revision();
  r.delay_seed_override = m.delay_seed_override();
  r.qos_profile = m.qos_profile().to_string();
  r.plan_exchange = m.plan_exchange() == msg::PLANS_RELAYED ? PlanExchange::kRelayed : PlanExchange::kDirect;
  return r;
}

ReferenceDefinition referenceOf(const msg::ReferenceDefinition& ref) {
  ReferenceDefinition r;
  r.x_m = ref.x_m();
  r.y_m = ref.y_m();
  r.heading_rad = ref.heading_rad();
  r.speed_mps = ref.speed_mps();
  for (const auto& t : ref.turns()) r.turns.push_back({t.from_s(), t.to_s(), t.rate_radps()});
  return r;
}

std::vector<UavSpec> uavsOf(const msg::Mission& m) {
  std::vector<UavSpec> uavs;
  for (const auto& u : m.uavs()) {
    UavSpec s;
    s.id = u.id();
    s.group = u.group();
    s.offset.right_m = u.right_m();
    s.offset.forward_m = u.forward_m();
    s.initial = fromState(u.initial());
    uavs.push_back(s);
  }
  return uavs;
}

}  // namespace

std::string fromMission(const msg::Mission& m, MissionInfo& out) {
  Check c("mission.");
  checkRun(c, m);
  checkControllerEnums(c, m);
  const ControllerParams params = fromController(m.controller());
  if (c.ok()) {
    const std::string bad = validate(params);
    if (!bad.empty()) return "mission.controller: " + bad;
  }
  checkReference(c, m.reference(), "reference");
  c.size("group_references", m.group_references().size(), msg::MAX_GROUP_REFERENCES);
  for (std::size_t g = 0; c.ok() && g < m.group_references().size(); ++g)
    checkReference(c, m.group_references()[g], "group_references[" + std::to_string(g) + "]");
  checkUavs(c, m);
  if (!c.ok()) return c.error();
  DelayModelParams delay;
  if (std::string bad = fromDelayModel(m.delay(), params.dt_s, delay); !bad.empty()) return bad;
  DisturbanceParams disturbance;
  const std::string bad_disturbance = fromDisturbance(m.disturbance(), disturbance);
  if (!bad_disturbance.empty()) return bad_disturbance;

  MissionInfo info;
  info.run = runOf(m);
  info.run.delay = delay;
  info.scenario = m.scenario().to_string();
  info.steps = m.steps();
  info.formation_tolerance_m = m.formation_tolerance_m();
  info.controller = params;
  info.reference = referenceOf(m.reference());
  for (const auto& r : m.group_references()) info.group_references.push_back(referenceOf(r));
  info.uavs = uavsOf(m);
  info.disturbance = disturbance;
  out = std::move(info);
  return {};
}

std::string compareBitwise(const ControllerParams& a, const ControllerParams& b) {
  // Integers, booleans and enumerators are exact as doubles.
  for (const ParamSpec& s : kControllerParams)
    if (!sameBits(s.get(a), s.get(b))) return s.member;
  return {};
}

namespace {

std::string compareReference(const ReferenceDefinition& a, const ReferenceDefinition& b,
                             const std::string& name) {
  if (!sameBits(a.x_m, b.x_m)) return name + ".x_m";
  if (!sameBits(a.y_m, b.y_m)) return name + ".y_m";
  if (!sameBits(a.heading_rad, b.heading_rad)) return name + ".heading_rad";
  if (!sameBits(a.speed_mps, b.speed_mps)) return name + ".speed_mps";
  if (a.turns.size() != b.turns.size()) return name + ".turns";
  for (std::size_t i = 0; i < a.turns.size(); ++i)
    if (!sameBits(a.turns[i].from_s, b.turns[i].from_s) || !sameBits(a.turns[i].to_s, b.turns[i].to_s) ||
        !sameBits(a.turns[i].rate_radps, b.turns[i].rate_radps))
      return name + ".turns[" + std::to_string(i) + "]";
  return {};
}

std::string compareUav(const UavSpec& a, const UavSpec& b, const std::string& name) {
  if (a.id != b.id) return name + ".id";
  if (a.group != b.group) return name + ".group";
  if (!sameBits(a.offset.right_m, b.offset.right_m) || !sameBits(a.offset.forward_m, b.offset.forward_m))
    return name + ".offset";
  const VehicleState &s = a.initial, &t = b.initial;
  if (!sameBits(s.x_m, t.x_m) || !sameBits(s.y_m, t.y_m) || !sameBits(s.heading_rad, t.heading_rad) ||
      !sameBits(s.speed_mps, t.speed_mps) || !sameBits(s.roll_rad, t.roll_rad))
    return name + ".initial";
  return {};
}

}  // namespace

std::string compareGeometry(const MissionInfo& m, const Scenario& sc) {
  std::string d = compareReference(m.reference, sc.reference, "reference");
  if (!d.empty()) return d;
  if (m.group_references.size() != sc.group_references.size()) return "group_references";
  for (std::size_t g = 0; g < m.group_references.size(); ++g)
    if (!(d = compareReference(m.group_references[g], sc.group_references[g],
                               "group_references[" + std::to_string(g) + "]")).empty())
      return d;
  if (m.uavs.size() != sc.uavs.size()) return "uavs";
  for (std::size_t i = 0; i < m.uavs.size(); ++i)
    if (!(d = compareUav(m.uavs[i], sc.uavs[i], "uavs[" + std::to_string(i) + "]")).empty()) return d;
  return {};
}

}  // namespace skein::dds
