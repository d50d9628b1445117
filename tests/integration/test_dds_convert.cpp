// skein_dds without a network: the IDL conversions carry every value exactly (through CDR
// serialisation, as on the wire), received samples with bad fields are rejected with a message
// naming the field, and the delay model is read from a QoS profile's properties.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "skein/dds/profiles.hpp"
#include "skein/dds/convert.hpp"
#include "skein/controller/params_table.hpp"
#include "skein/eval/simulation.hpp"
#include "skeinPubSubTypes.h"
#include "skein_paramsPubSubTypes.h"

using namespace skein;
using namespace skein::dds;

namespace {

const std::string kSource = SKEIN_SOURCE_DIR;

// Serialises and deserialises `in` with its generated PubSubType, as DDS does on the wire.
template <typename PubSub, typename T>
T wire(const T& in) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<T*>(&in))());
  EXPECT_TRUE(type.serialize(const_cast<T*>(&in), &payload));
  T out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

Scenario paperArrow() { return loadScenario(kSource + "/deploy/scenarios/paper_arrow.yaml"); }

RunSettings settings() {
  RunSettings r;
  r.run_id = 0x1234567890abcdefULL;
  r.mission_id = "test";
  r.delay = {0, 2, 0.25, 99};
  r.delay_seed_override = true;
  r.qos_profile = "paper_delay";
  return r;
}

}  // namespace

TEST(DdsConvert, MissionCarriesEveryValueBitwise) {
  Scenario sc = paperArrow();
  // Values that text would round: the transport must not.
  sc.controller.weights.q_position = 1.0 / 3.0;
  sc.uavs[0].initial.x_m = std::nextafter(2716.2, 1e9);
  sc.reference.turns[0].rate_radps = 0.1 + 0.2;
  const msg::Mission m = wire<msg::MissionPubSubType>(toMission(sc, settings()));
  MissionInfo info;
  ASSERT_EQ(fromMission(m, info), "");
  EXPECT_EQ(compareBitwise(info.controller, sc.controller), "");
  EXPECT_EQ(info.steps, sc.steps());
  EXPECT_EQ(info.run.run_id, settings().run_id);
  EXPECT_EQ(info.run.delay.seed, 99u);
  EXPECT_TRUE(info.run.delay_seed_override);
  EXPECT_EQ(info.run.qos_profile, "paper_delay");
  EXPECT_EQ(info.run.plan_exchange, PlanExchange::kDirect);
  RunSettings relayed = settings();
  relayed.plan_exchange = PlanExchange::kRelayed;
  MissionInfo info_relayed;
  ASSERT_EQ(fromMission(wire<msg::MissionPubSubType>(toMission(sc, relayed)), info_relayed), "");
  EXPECT_EQ(info_relayed.run.plan_exchange, PlanExchange::kRelayed);
  ASSERT_EQ(info.uavs.size(), sc.uavs.size());
  for (std::size_t i = 0; i < sc.uavs.size(); ++i) {
    EXPECT_EQ(info.uavs[i].id, sc.uavs[i].id);
    EXPECT_TRUE(sameBits(info.uavs[i].offset.right_m, sc.uavs[i].offset.right_m));
    EXPECT_TRUE(sameBits(info.uavs[i].offset.forward_m, sc.uavs[i].offset.forward_m));
    EXPECT_TRUE(sameBits(info.uavs[i].initial.x_m, sc.uavs[i].initial.x_m));
    EXPECT_TRUE(sameBits(info.uavs[i].initial.heading_rad, sc.uavs[i].initial.heading_rad));
    EXPECT_TRUE(sameBits(info.uavs[i].initial.speed_mps, sc.uavs[i].initial.speed_mps));
  }
  ASSERT_EQ(info.reference.turns.size(), sc.reference.turns.size());
  EXPECT_TRUE(sameBits(info.reference.turns[0].rate_radps, sc.reference.turns[0].rate_radps));
  EXPECT_TRUE(sameBits(info.reference.heading_rad, sc.reference.heading_rad));
  // Safe mode's parameters travel too (the values above are the defaults: change them).
  sc.controller.safety.separation_m = 100.0 / 3.0 + 100;
  sc.controller.safety.lookahead_steps = 17;
  ASSERT_EQ(fromMission(wire<msg::MissionPubSubType>(toMission(sc, settings())), info), "");
  EXPECT_EQ(compareBitwise(info.controller, sc.controller), "");
  EXPECT_EQ(info.controller.safety.lookahead_steps, 17);
  if (ipoptAvailable()) {  // the backend travels too (paper mode: IPOPT has no safety rows)
    sc.controller.avoidance = AvoidanceMode::kPaper;
    sc.controller.solver.backend = SolverBackend::kIpopt;
    ASSERT_EQ(fromMission(wire<msg::MissionPubSubType>(toMission(sc, settings())), info), "");
    EXPECT_EQ(info.controller.solver.backend, SolverBackend::kIpopt);
    EXPECT_EQ(info.controller.avoidance, AvoidanceMode::kPaper);
  }
}

// Each parameter of the table on its own: changed, it travels through the IDL (and CDR) and
// back exactly, and compareBitwise names it.
TEST(DdsConvert, EveryControllerParameterTravelsAndIsCompared) {
  const ControllerParams defaults;
  for (const ParamSpec& s : kControllerParams) {
    const double v = s.get(defaults);
    double changed_value = v * 1.5 + 1.0 / 3.0;
    if (s.kind == ParamKind::kInteger) changed_value = v + 1;
    if (s.kind == ParamKind::kBoolean) changed_value = 1 - v;
    if (s.kind == ParamKind::kChoice) changed_value = std::fmod(v + 1, static_cast<double>(s.choice_count));
    ControllerParams changed = defaults;
    s.set(changed, changed_value);
    EXPECT_EQ(compareBitwise(changed, defaults), s.member) << s.key;
    const ControllerParams back =
        fromController(wire<msg::ControllerParamsPubSubType>(toController(changed)));
    EXPECT_EQ(compareBitwise(back, changed), "") << s.key;
    EXPECT_TRUE(sameBits(s.get(back), changed_value)) << s.key;
  }
}

TEST(DdsConvert, AgentFromMissionFliesBitwiseLikeTheSimulator) {
  // Every input of UavAgentCore rebuilt from the wire: 30 steps, identical bits.
  const Scenario sc = paperArrow();
  MissionInfo info;
  ASSERT_EQ(fromMission(wire<msg::MissionPubSubType>(toMission(sc, settings())), info), "");
  const ReferenceTrajectory ref_sim(sc.reference), ref_agent(info.reference);
  UavAgentCore a(sc.uavs[3].id, sc.uavs[3].offset, sc.uavs[3].initial, sc.controller, DelayModel({}, sc.controller.dt_s));
  UavAgentCore b(info.uavs[3].id, info.uavs[3].offset, info.uavs[3].initial, info.controller, DelayModel({}, info.controller.dt_s));
  std::vector<ReferencePoint> wa, wb;
  for (int k = 0; k < 30; ++k) {
    ref_sim.window(k, sc.controller.horizon, sc.dt_s, wa);
    std::vector<ReferencePoint> published;
    ASSERT_EQ(fromReferenceWindow(wire<msg::ReferenceWindowPubSubType>(toReferenceWindow(1, k, wa)),
                                  sc.controller.horizon, published),
              "");
    ref_agent.window(k, info.controller.horizon, info.controller.dt_s, wb);
    for (std::size_t s = 0; s < wa.size(); ++s) {
      EXPECT_TRUE(sameBits(wa[s].x_m, wb[s].x_m) && sameBits(wa[s].x_m, published[s].x_m)) << k;
      EXPECT_TRUE(sameBits(wa[s].heading_rad, wb[s].heading_rad)) << k;
    }
    std::vector<Obstacle> obstacles;
    ASSERT_EQ(fromObstacleMap(wire<msg::ObstacleMapPubSubType>(toObstacleMap(1, 1, sc.obstacles)), obstacles), "");
    const StepRecord ra = a.step(k, wa, sc.obstacles);
    const StepRecord rb = b.step(k, wb, obstacles);
    ASSERT_TRUE(sameBits(ra.state.x_m, rb.state.x_m) && sameBits(ra.state.y_m, rb.state.y_m)) << k;
    ASSERT_TRUE(sameBits(ra.command(0), rb.command(0)) && sameBits(ra.command(1), rb.command(1))) << k;
  }
}

TEST(DdsConvert, PlanAndTelemetryRoundTrip) {
  NeighbourPlan p;
  p.id = 4;
  p.step = 17;
  p.plan_length = 5;
  for (int s = 0; s <= 5; ++s) p.positions[s] = Position(1000.0 / 3 + s, -2000.0 / 7 - s);
  p.distance_error_m = 12.5;
  p.obstacle_active = true;
  NeighbourPlan q;
  ASSERT_EQ(fromPlan(wire<msg::UavPlanPubSubType>(toPlan(9, p)), 5, q), "");
  EXPECT_EQ(q.id, 4);
  EXPECT_EQ(q.step, 17);
  EXPECT_TRUE(q.obstacle_active);
  for (int s = 0; s <= 5; ++s) EXPECT_TRUE(sameBits(q.positions[s].x(), p.positions[s].x()));

  StepRecord r;
  r.step = 3;
  r.t_s = 1.5;
  r.id = 2;
  r.state = {10, 20, 1.0, 150, 0.1};
  r.command << 151, 0.05;
  r.avoiding_ids = {1, 3};
  r.plan_ages_steps = {1, 2, 3};
  r.solve_us = 123.4;
  r.iterations = 17;
  r.solver_status = SolverStatus::kMaxIterations;
  r.cost = 0.75;
  AgentCounters c;
  c.missing_plans = 2;
  StepRecord back;
  AgentCounters cb;
  r.distance_error_m = p.distance_error_m;
  r.obstacle_active = p.obstacle_active;
  // The telemetry carries the plan made at its step: another one is a programming error.
  EXPECT_THROW(toTelemetry(9, r, c, p), std::invalid_argument);  // p is UAV 4's, step 17
  NeighbourPlan mine = p;
  mine.id = r.id;
  mine.step = r.step;
  const msg::UavTelemetry t = wire<msg::UavTelemetryPubSubType>(toTelemetry(9, r, c, mine));
  ASSERT_EQ(fromTelemetry(t, 400, back, cb), "");
  EXPECT_EQ(logCsvRow(back), logCsvRow(r));
  EXPECT_EQ(cb.missing_plans, 2u);
  // The plan it carries is the UavPlan the ground station relays: bitwise the direct one but for
  // the send time.
  msg::UavPlan relayed;
  ASSERT_EQ(planOfTelemetry(t, 5, 12345, relayed), "");
  EXPECT_EQ(relayed.sent_ns(), 12345);
  msg::UavPlan direct = toPlan(9, mine, 12345);
  EXPECT_TRUE(wire<msg::UavPlanPubSubType>(relayed) == wire<msg::UavPlanPubSubType>(direct));
  ASSERT_EQ(fromPlan(wire<msg::UavPlanPubSubType>(relayed), 5, q), "");
  EXPECT_EQ(q.id, 2);
  EXPECT_EQ(q.step, 3);
  EXPECT_TRUE(q.obstacle_active);
  EXPECT_TRUE(sameBits(q.distance_error_m, 12.5));
  for (int s = 0; s <= 5; ++s)
    EXPECT_TRUE(sameBits(q.positions[s].x(), p.positions[s].x()) && sameBits(q.positions[s].y(), p.positions[s].y()));
}

namespace {

// A telemetry sample of the step that made p, with one bad field at a time, and the plan it carries.
void expectInvalidTelemetryRejected(const NeighbourPlan& p) {
  StepRecord r;
  r.id = p.id;  // the record of the step that made p
  r.step = p.step;
  r.state = {0, 0, 0, 150, 0};
  r.command << 150, 0;
  r.desired_position = Position(0, 0);
  msg::UavTelemetry t = toTelemetry(1, r, {}, p);
  t.state().speed_mps(std::nan(""));
  StepRecord rb;
  AgentCounters cb;
  EXPECT_NE(fromTelemetry(t, 10, rb, cb).find("state.speed_mps"), std::string::npos);
  t = toTelemetry(1, r, {}, p);
  t.step(10);
  EXPECT_NE(fromTelemetry(t, 10, rb, cb).find("step: 10"), std::string::npos);
  // The plan inside a telemetry sample is checked as a plan is.
  t = toTelemetry(1, r, {}, p);
  msg::UavPlan relayed;
  t.plan_positions()[4].x_m(std::numeric_limits<double>::infinity());
  EXPECT_NE(planOfTelemetry(t, 5, 0, relayed).find("positions[4]"), std::string::npos)
      << planOfTelemetry(t, 5, 0, relayed);
  t = toTelemetry(1, r, {}, p);
  EXPECT_NE(planOfTelemetry(t, 7, 0, relayed).find("positions length 6"), std::string::npos);
}

// A mission with one bad field at a time, and the clock and plan exchange that do not go together.
void expectInvalidMissionRejected() {
  msg::Mission mission = toMission(paperArrow(), settings());
  MissionInfo info;
  mission.controller().weights().q_heading(-1);
  EXPECT_NE(fromMission(mission, info).find("controller.weights.q_heading"), std::string::npos);
  mission = toMission(paperArrow(), settings());
  mission.uavs()[1].id(mission.uavs()[0].id());
  EXPECT_NE(fromMission(mission, info).find("unique"), std::string::npos);
  mission = toMission(paperArrow(), settings());
  mission.uavs()[2].initial().x_m(std::numeric_limits<double>::infinity());
  EXPECT_NE(fromMission(mission, info).find("uavs[2].initial.x_m"), std::string::npos);
  mission = toMission(paperArrow(), settings());
  mission.controller().horizon(0);
  EXPECT_NE(fromMission(mission, info).find("horizon"), std::string::npos);
  // Relayed plans ride on the lockstep ticks: not with the realtime clock.
  mission = toMission(paperArrow(), settings());
  mission.clock_mode(msg::REALTIME);
  mission.plan_exchange(msg::PLANS_RELAYED);
  EXPECT_NE(fromMission(mission, info).find("plan_exchange"), std::string::npos);
  RunSettings realtime_relayed = settings();
  realtime_relayed.realtime = true;
  realtime_relayed.plan_exchange = PlanExchange::kRelayed;
  EXPECT_THROW(toMission(paperArrow(), realtime_relayed), std::invalid_argument);
}

}  // namespace

TEST(DdsConvert, InvalidSamplesAreRejectedNamingTheField) {
  NeighbourPlan p;
  p.id = 2;
  p.step = 5;
  p.plan_length = 5;
  for (int s = 0; s <= 5; ++s) p.positions[s] = Position(100.0 * s, 0);  // Eigen does not zero them
  msg::UavPlan m = toPlan(1, p);
  NeighbourPlan out;
  m.positions()[3].y_m(std::numeric_limits<double>::quiet_NaN());
  EXPECT_NE(fromPlan(m, 5, out).find("positions[3]"), std::string::npos) << fromPlan(m, 5, out);
  m = toPlan(1, p);
  m.positions().resize(40);  // beyond the IDL bound
  EXPECT_NE(fromPlan(m, 5, out).find("positions length 40"), std::string::npos);
  m = toPlan(1, p);
  m.distance_error_m(std::numeric_limits<double>::infinity());
  EXPECT_NE(fromPlan(m, 5, out).find("distance_error_m"), std::string::npos);

  expectInvalidTelemetryRejected(p);
  expectInvalidMissionRejected();

  msg::ObstacleMap map = toObstacleMap(1, 1, {{0, 0, 100}});
  map.obstacles()[0].radius_m(-1);
  std::vector<Obstacle> obstacles;
  EXPECT_NE(fromObstacleMap(map, obstacles).find("obstacles[0].radius_m"), std::string::npos);
}

// A second formation's reference and each UAV's group travel; a group the mission does not
// define is refused naming the field.
TEST(DdsConvert, FormationGroupsTravelAndAnUndefinedGroupIsRefused) {
  Scenario sc = paperArrow();
  ReferenceDefinition b = sc.reference;
  b.x_m = 20000.0 / 3.0;
  b.heading_rad = -M_PI / 2;
  sc.group_references.push_back(b);
  sc.uavs[2].group = 1;
  msg::Mission m = wire<msg::MissionPubSubType>(toMission(sc, settings()));
  MissionInfo info;
  ASSERT_EQ(fromMission(m, info), "");
  ASSERT_EQ(info.group_references.size(), 1u);
  EXPECT_TRUE(sameBits(info.referenceOf(1).x_m, b.x_m));
  EXPECT_TRUE(sameBits(info.referenceOf(1).heading_rad, b.heading_rad));
  ASSERT_EQ(info.referenceOf(1).turns.size(), b.turns.size());
  EXPECT_EQ(info.uavs[2].group, 1);
  EXPECT_EQ(info.uavs[1].group, 0);
  EXPECT_EQ(compareGeometry(info, sc), "");  // the ground station's self-check
  MissionInfo moved = info;
  moved.group_references[0].y_m = std::nextafter(moved.group_references[0].y_m, 1e9);
  EXPECT_EQ(compareGeometry(moved, sc), "group_references[0].y_m");
  moved = info;
  moved.uavs[2].group = 0;
  EXPECT_EQ(compareGeometry(moved, sc), "uavs[2].group");
  m.uavs()[3].group(2);
  EXPECT_NE(fromMission(m, info).find("uavs[3].group"), std::string::npos) << fromMission(m, info);
  m.uavs()[3].group(-1);
  EXPECT_NE(fromMission(m, info).find("uavs[3].group"), std::string::npos);
  // More groups than the mission carries are refused when it is made.
  Scenario many = sc;
  many.group_references.assign(8, b);
  EXPECT_THROW(toMission(many, settings()), std::invalid_argument);
  m = toMission(sc, settings());
  m.group_references()[0].speed_mps(std::numeric_limits<double>::quiet_NaN());
  EXPECT_NE(fromMission(m, info).find("group_references[0].speed_mps"), std::string::npos);
}

TEST(DdsConvert, ScenarioBeyondTheIdlBoundsIsRefused) {
  Scenario sc = paperArrow();
  while (sc.uavs.size() <= 128) {
    UavSpec u = sc.uavs.back();
    u.id += 100;
    sc.uavs.push_back(u);
  }
  EXPECT_THROW(toMission(sc, settings()), std::invalid_argument);
}

TEST(DdsQosProfiles, DelayModelOfEachProfile) {
  struct Case {
    const char* file;
    DelayModelParams expected;
  };
  // All four files define the same profile names: one process can hold only one of them in
  // Fast DDS's profile manager, so each case reads the properties through a fresh child.
  const Case cases[] = {{"ideal", {0, 0, 0.0, 1}},
                        {"paper_delay", {0, 2, 0.0, 1}},
                        {"fixed2", {2, 2, 0.0, 1}},
                        {"lossy", {0, 2, 0.2, 1}}};
  for (const Case& c : cases) {
    const std::string path = kSource + "/deploy/qos/" + c.file + ".xml";
    SCOPED_TRACE(path);
    EXPECT_EXIT(
        {
          const DelayModelParams d = delayModelFromQosFile(path);
          checkQosProfiles(path);
          const bool ok = d.min_steps == c.expected.min_steps && d.max_steps == c.expected.max_steps &&
                          d.drop_probability == c.expected.drop_probability && d.seed == c.expected.seed;
          std::exit(ok ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "");
  }
}

TEST(DdsQosProfiles, BadPropertiesNameTheKeyAndValue) {
  using eprosima::fastrtps::rtps::Property;
  using eprosima::fastrtps::rtps::PropertyPolicy;
  auto props = [](const char* min_s, const char* max_s, const char* drop) {
    PropertyPolicy p;
    p.properties().emplace_back("skein.delay.min_steps", min_s);
    p.properties().emplace_back("skein.delay.max_steps", max_s);
    if (drop) p.properties().emplace_back("skein.delay.drop_probability", drop);
    return p;
  };
  EXPECT_EQ(delayModelFromProperties(props("1", "3", "0.5"), "f.xml").max_steps, 3);
  auto message = [](const PropertyPolicy& p) {
    try {
      delayModelFromProperties(p, "f.xml");
    } catch (const DdsError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string a = message(props("-1", "2", nullptr));
  EXPECT_NE(a.find("f.xml"), std::string::npos) << a;
  EXPECT_NE(a.find("skein.delay.min_steps"), std::string::npos) << a;
  EXPECT_NE(a.find("'-1'"), std::string::npos) << a;
  EXPECT_NE(message(props("3", "2", nullptr)).find("skein.delay.max_steps"), std::string::npos);
  EXPECT_NE(message(props("0", "2", "1.5")).find("'1.5'"), std::string::npos);
  EXPECT_NE(message(props("0", "2x", nullptr)).find("'2x'"), std::string::npos);
  PropertyPolicy missing;
  EXPECT_NE(message(missing).find("missing"), std::string::npos);
}
