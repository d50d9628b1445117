// Writes the received-sample fuzzer's seed corpus: one valid sample of every message type from
// paper_arrow, as its writer publishes it (type byte + CDR bytes, samples.hpp). Usage: DIR.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "samples.hpp"
#include "skein/dds/convert.hpp"
#include "skein/uav/held_plan.hpp"
#include "skein/model/reference.hpp"
#include "skeinPubSubTypes.h"

namespace {

using namespace skein;
using namespace skein::fuzz;
namespace msg = skein::msg;

template <typename PubSubType, typename Message>
void write(const std::filesystem::path& dir, SampleType t, Message m, int variant = 0) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  if (!type.serialize(&m, &payload)) throw std::runtime_error(std::string("cannot serialize ") + sampleTypeName(t));
  std::ofstream out(dir / (std::string(sampleTypeName(t)) + "-" + std::to_string(variant)), std::ios::binary);
  const char tag = static_cast<char>(t);
  out.write(&tag, 1);
  out.write(reinterpret_cast<const char*>(payload.data), payload.length);
}

NeighbourPlan planOf(const SampleContext& c, const UavSpec& u, std::int64_t step) {
  NeighbourPlan p;
  p.id = u.id;
  p.step = step;
  p.plan_length = c.plan_length;
  for (int s = 0; s <= p.plan_length; ++s)
    p.positions[s] = Position(u.initial.x_m + s * 10.0, u.initial.y_m + s * 70.0);
  p.distance_error_m = 12.5;
  return p;
}

StepRecord recordOf(const UavSpec& u, std::int64_t step, double dt_s) {
  StepRecord r;
  r.step = step;
  r.t_s = static_cast<double>(step) * dt_s;
  r.id = u.id;
  r.state = u.initial;
  r.command << u.initial.speed_mps, 0.1;
  r.desired_position = Position(u.initial.x_m + 5, u.initial.y_m - 5);
  r.distance_error_m = 12.5;
  r.avoiding_ids = {2};
  r.plan_ages_steps = {1, 1, 2};
  r.solve_us = 850;
  r.iterations = 7;
  r.cost = 3.25;
  return r;
}

// A lost UAV's slot as the ground station holds it: its plan continued (held_plan.hpp) and
// flagged held, on skein_plan, in a relayed tick, and its last telemetry on skein_held_state (a
// UavTelemetry: the telemetry target checks it as the restarted agent does).
void writeHeld(const std::filesystem::path& dir, const SampleContext& c, std::uint64_t run_id) {
  const UavSpec& u = c.scenario.uavs.back();
  const NeighbourPlan last = planOf(c, u, 40);
  msg::UavPlan held = dds::toPlan(run_id, heldPlan(last, 46), 2'000'000);
  held.held(true);
  write<msg::UavPlanPubSubType>(dir, SampleType::kPlan, held, 1);
  msg::UavPlan far = dds::toPlan(run_id, heldPlan(last, 40 + 4000), 2'000'000);  // long held: far continued
  far.held(true);
  write<msg::UavPlanPubSubType>(dir, SampleType::kPlan, far, 2);
  msg::StepTick tick;
  tick.run_id(run_id);
  tick.step(47);
  tick.obstacle_revision(1);
  tick.plans().push_back(held);
  write<msg::StepTickPubSubType>(dir, SampleType::kTick, tick, 2);
  write<msg::UavTelemetryPubSubType>(dir, SampleType::kTelemetry,
                                     dds::toTelemetry(run_id, recordOf(u, 40, c.scenario.dt_s), {}, last), 1);
  StepRecord turning = recordOf(u, 40, c.scenario.dt_s);  // held state in a turn at the roll bound
  turning.command << c.scenario.controller.bounds.speed_max_mps, c.scenario.controller.bounds.roll_max_rad;
  NeighbourPlan arc = last;
  for (int s = 0; s <= arc.plan_length; ++s)
    arc.positions[s] = Position(u.initial.x_m + 300 * std::sin(0.2 * s), u.initial.y_m + 300 * std::cos(0.2 * s));
  write<msg::UavTelemetryPubSubType>(dir, SampleType::kTelemetry, dds::toTelemetry(run_id, turning, {}, arc), 2);
}

// A run over a link beyond whole steps: latency, bursts, outages, loss with range.
dds::RunSettings linkedRun(dds::RunSettings run) {
  run.delay.latency_ms = 1000;
  run.delay.jitter_ms = 300;
  run.delay.burst_loss = 0.2;
  run.delay.burst_s = 2;
  run.delay.outage_every_s = 60;
  run.delay.outage_s = 5;
  run.delay.range_half_loss_m = 4000;
  run.delay.range_width_m = 400;
  return run;
}

void writeCorpus(const std::filesystem::path& dir) {
  const SampleContext c = paperContext();
  const Scenario& sc = c.scenario;
  dds::RunSettings run;
  run.run_id = 0x5eed;
  run.mission_id = "paper_arrow-fuzz-1";
  run.qos_profile = "paper_delay";
  write<msg::MissionPubSubType>(dir, SampleType::kMission, dds::toMission(sc, run));
  Scenario grouped = sc;  // two formations (head_on): group_references and UavSlot.group
  ReferenceDefinition other = sc.reference;
  other.x_m += 20000;
  other.heading_rad += kPi;
  grouped.group_references.push_back(other);
  grouped.uavs.back().group = 1;
  write<msg::MissionPubSubType>(dir, SampleType::kMission, dds::toMission(grouped, run), 1);
  Scenario disturbed = sc;  // a disturbance the fuzzer starts from (issue 28)
  disturbed.disturbance = {15, 270, Turbulence::kModerate, 2, 0.5, 0.5, 4, 0.8, 9};
  write<msg::MissionPubSubType>(dir, SampleType::kMission, dds::toMission(disturbed, run), 2);
  write<msg::MissionPubSubType>(dir, SampleType::kMission, dds::toMission(sc, linkedRun(run)), 3);
  const auto window = ReferenceTrajectory(sc.reference).window(3, c.horizon, sc.dt_s);
  write<msg::ReferenceWindowPubSubType>(dir, SampleType::kReference, dds::toReferenceWindow(run.run_id, 3, window));
  write<msg::ObstacleMapPubSubType>(dir, SampleType::kObstacles, dds::toObstacleMap(run.run_id, 1, sc.obstacles));
  // A map with a moving obstacle: the fuzzer starts from valid velocities too.
  std::vector<Obstacle> moving = sc.obstacles;
  moving.push_back({10000, -700, 300, -20, 100});
  write<msg::ObstacleMapPubSubType>(dir, SampleType::kObstacles, dds::toObstacleMap(run.run_id, 2, moving), 1);
  const UavSpec& u = sc.uavs.front();
  const NeighbourPlan plan = planOf(c, u, 3);
  write<msg::UavPlanPubSubType>(dir, SampleType::kPlan, dds::toPlan(run.run_id, plan, 1'000'000));
  msg::StepTick tick;
  tick.run_id(run.run_id);
  tick.step(4);
  tick.obstacle_revision(1);
  tick.reference(dds::toReferenceWindow(run.run_id, 4, window).points());
  for (const UavSpec& v : sc.uavs) tick.plans().push_back(dds::toPlan(run.run_id, planOf(c, v, 3), 1'000'000));
  write<msg::StepTickPubSubType>(dir, SampleType::kTick, tick);
  msg::StepTick stop;
  stop.run_id(run.run_id);
  stop.step(9);
  stop.stop(true);
  stop.reason("ground station: run complete");
  write<msg::StepTickPubSubType>(dir, SampleType::kTick, stop, 1);
  write<msg::UavTelemetryPubSubType>(dir, SampleType::kTelemetry,
                                     dds::toTelemetry(run.run_id, recordOf(u, 3, sc.dt_s), {}, plan));
  writeHeld(dir, c, run.run_id);
  msg::AgentStatus status;
  status.id(u.id);
  status.run_id(run.run_id);
  status.state(msg::AGENT_RUNNING);
  status.step(3);
  status.pid(4242);
  status.host("skein-host");
  status.plan_writers_matched(4);
  status.plan_readers_matched(4);
  status.plan_delivery_histogram(std::vector<std::uint32_t>(msg::DELIVERY_BUCKETS, 0));
  status.plan_delivery_histogram()[80] = 3;
  status.plan_delivery_count(3);
  status.plan_delivery_max_us(1100.5);
  write<msg::AgentStatusPubSubType>(dir, SampleType::kStatus, status);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  try {
    std::filesystem::create_directories(argv[1]);
    writeCorpus(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  return 0;
}
