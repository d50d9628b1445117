// Test helper: a badly behaved participant. It waits for a mission, then until the run stops
// publishes, with the run's id, samples that every receiver must drop: plans with a NaN position
// or the wrong number of points (as UAV <first roster id>), telemetry with a NaN speed, telemetry
// of the second roster UAV whose plan has a NaN, a reference window with a NaN, an obstacle map (newer revision) with a negative radius.
// Usage: skein_rogue_publisher --domain D --dds FILE --qos FILE
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>

#include "skein/dds/inbox.hpp"
#include "skein/dds/participant.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/signals.hpp"
#include "skein/dds/convert.hpp"
#include "skein/dds/topics.hpp"
#include "skeinPubSubTypes.h"

using namespace skein;
using namespace skein::dds;

int main(int argc, char** argv) {
  int domain = 0;
  std::string dds_file, qos_file;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--domain") domain = std::stoi(argv[i + 1]);
    if (k == "--dds") dds_file = argv[i + 1];
    if (k == "--qos") qos_file = argv[i + 1];
  }
  Wakeup wakeup;
  SignalWatcher signals(wakeup, false);
  loadProfileFile(dds_file, "--dds");
  loadQosFiles(qos_file);
  Inbox<msg::Mission> missions(wakeup);
  Inbox<msg::StepTick> ticks(wakeup);
  auto dds = std::make_unique<Participant>(domain, dds_file);
  dds->reader(dds->topic<msg::MissionPubSubType>(kMissionTopic), kMissionProfile, &missions);
  dds->reader(dds->topic<msg::StepTickPubSubType>(kTickTopic), kTickProfile, &ticks);
  auto* plan_w = dds->writer(dds->topic<msg::UavPlanPubSubType>(kPlanTopic), kPlanProfile);
  auto* tele_w = dds->writer(dds->topic<msg::UavTelemetryPubSubType>(kTelemetryTopic), kTelemetryProfile);
  auto* ref_w = dds->writer(dds->topic<msg::ReferenceWindowPubSubType>(kReferenceTopic), kReferenceProfile);
  auto* obst_w = dds->writer(dds->topic<msg::ObstacleMapPubSubType>(kObstaclesTopic), kObstaclesProfile);

  std::uint64_t seen = 0;
  MissionInfo mission;
  bool have = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!have && signals.stopSignal() == 0 && std::chrono::steady_clock::now() < give_up) {
    wakeup.waitFor(seen, std::chrono::milliseconds(100));
    for (auto& m : missions.drain()) have = have || fromMission(m.sample, mission).empty();
  }
  if (!have) return 1;
  const std::uint64_t run = mission.run.run_id;
  const int victim = mission.uavs.front().id;
  const int N = mission.controller.planSteps();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int sent = 0;
  bool stop = false;
  while (!stop && signals.stopSignal() == 0 && std::chrono::steady_clock::now() < give_up) {
    NeighbourPlan p;
    p.id = victim;
    p.step = 1 + sent % 50;
    p.horizon = N;
    for (int s = 0; s <= N; ++s) p.positions[s] = Position(1000.0 + s, 2000.0);
    msg::UavPlan bad = toPlan(run, p);
    bad.positions()[2].x_m(nan);
    plan_w->write(&bad);
    msg::UavPlan short_plan = toPlan(run, p);
    short_plan.positions().resize(2);
    plan_w->write(&short_plan);
    StepRecord r;
    r.id = victim;
    r.step = 1 + sent % 50;
    r.state = {0, 0, 0, nan, 0};
    r.command << 150, 0;
    msg::UavTelemetry t = toTelemetry(run, r, {}, p);
    tele_w->write(&t);
    // A valid record of the second roster UAV that carries a plan with a NaN: the ground station
    // must check the plan it would relay.
    if (mission.uavs.size() > 1) {
      StepRecord r2 = r;
      r2.id = mission.uavs[1].id;
      r2.state = {0, 0, 0, 150, 0};
      r2.desired_position = Position(0, 0);
      r2.priority_rank = 1;
      NeighbourPlan p2 = p;
      p2.id = r2.id;
      msg::UavTelemetry t2 = toTelemetry(run, r2, {}, p2);
      t2.plan_positions()[1].y_m(nan);
      tele_w->write(&t2);
    }
    std::vector<ReferencePoint> window(static_cast<std::size_t>(N) + 1, ReferencePoint{0, 0, 0, 150, 0});
    window[1].y_m = nan;
    msg::ReferenceWindow w = toReferenceWindow(run, 1 + sent % 50, window);
    ref_w->write(&w);
    msg::ObstacleMap map = toObstacleMap(run, 1000 + sent, {{0, 0, 100}});
    map.obstacles()[0].radius_m(-5);
    obst_w->write(&map);
    ++sent;
    wakeup.waitFor(seen, std::chrono::milliseconds(5));
    for (auto& t2 : ticks.drain()) stop = stop || (t2.sample.run_id() == run && t2.sample.stop());
  }
  std::printf("rogue: sent %d rounds of invalid samples\n", sent);
  return 0;
}
