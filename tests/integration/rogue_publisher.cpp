// Test helper: a badly behaved participant. It waits for a mission, then until the run stops
// publishes, with the run's id, samples that every receiver must drop: plans with a NaN position
// or the wrong number of points (as UAV <first roster id>), telemetry with a NaN speed, telemetry
// of the second roster UAV whose plan has a NaN, a reference window with a NaN, an obstacle map (newer revision) with a negative radius.
// With --speak-as U (and --security DIR: a fleet member's files) it writes instead only valid
// plans and telemetry as the first roster UAV, in UAV U's own partitions: every one must be
// dropped for it.
// Usage: skein_rogue_publisher --domain D --dds FILE --qos FILE [--security DIR] [--speak-as U]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "skein/dds/inbox.hpp"
#include "skein/dds/participant.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/signals.hpp"
#include "skein/dds/convert.hpp"
#include "skein/dds/topics.hpp"
#include "skeinPubSubTypes.h"

using namespace skein;
using namespace skein::dds;

namespace {

struct Options {
  int domain = 0;
  std::string dds_file, qos_file, security_dir;
  int speak_as = -1;  // >= 0: write as this UAV (its partitions), plans and telemetry only
};

Options parseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--domain") o.domain = std::stoi(argv[i + 1]);
    if (k == "--dds") o.dds_file = argv[i + 1];
    if (k == "--qos") o.qos_file = argv[i + 1];
    if (k == "--security") o.security_dir = argv[i + 1];
    if (k == "--speak-as") o.speak_as = std::stoi(argv[i + 1]);
  }
  return o;
}

// The participant with the readers it listens on and the writers of the invalid samples (in the
// run's partition, which it joins once it has the mission).
struct Rogue {
  Rogue(const Options& o, Wakeup& wakeup) : missions(wakeup), ticks(wakeup), speak_as(o.speak_as) {
    loadProfileFile(o.dds_file, "--dds");
    loadQosFiles(o.qos_file);
    dds = std::make_unique<Participant>(o.domain, o.dds_file, o.security_dir);
    if (speak_as >= 0) dds->speakAs(speak_as);
    dds->reader(dds->topic<msg::MissionPubSubType>(kMissionTopic), kMissionProfile, &missions);
  }
  void join(std::uint64_t run) {
    dds->joinRun(run);
    const Scope r = Scope::kRun;
    dds->reader(dds->topic<msg::StepTickPubSubType>(kTickTopic), kTickProfile, &ticks, {}, r);
    const Scope own = speak_as >= 0 ? Scope::kRunUav : r;
    plan_w = dds->writer(dds->topic<msg::UavPlanPubSubType>(kPlanTopic), kPlanProfile, nullptr, {}, own);
    tele_w = dds->writer(dds->topic<msg::UavTelemetryPubSubType>(kTelemetryTopic), kTelemetryProfile, nullptr, {}, own);
    if (speak_as >= 0) return;
    ref_w = dds->writer(dds->topic<msg::ReferenceWindowPubSubType>(kReferenceTopic), kReferenceProfile, nullptr, {}, r);
    obst_w = dds->writer(dds->topic<msg::ObstacleMapPubSubType>(kObstaclesTopic), kObstaclesProfile, nullptr, {}, r);
  }
  Inbox<msg::Mission> missions;
  Inbox<msg::StepTick> ticks;
  int speak_as;
  std::unique_ptr<Participant> dds;
  fdds::DataWriter *plan_w = nullptr, *tele_w = nullptr, *ref_w = nullptr, *obst_w = nullptr;
};

// Plans with a NaN position and with too few points, as `p.id`.
void sendBadPlans(Rogue& rogue, std::uint64_t run, const NeighbourPlan& p) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  msg::UavPlan bad = toPlan(run, p);
  bad.positions()[2].x_m(nan);
  rogue.plan_w->write(&bad);
  msg::UavPlan short_plan = toPlan(run, p);
  short_plan.positions().resize(2);
  rogue.plan_w->write(&short_plan);
}

// Telemetry with a NaN speed, and a valid record of the second roster UAV that carries a plan
// with a NaN: the ground station must check the plan it would relay.
void sendBadTelemetry(Rogue& rogue, std::uint64_t run, const MissionInfo& mission, const NeighbourPlan& p) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  StepRecord r;
  r.id = p.id;
  r.step = p.step;
  r.state = {0, 0, 0, nan, 0};
  r.command << 150, 0;
  msg::UavTelemetry t = toTelemetry(run, r, {}, p);
  rogue.tele_w->write(&t);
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
    rogue.tele_w->write(&t2);
  }
}

// One round of every kind of invalid sample; `sent` rounds went before it.
void sendRound(Rogue& rogue, std::uint64_t run, const MissionInfo& mission, int sent) {
  const int N = mission.controller.planLength();
  NeighbourPlan p;
  p.id = mission.uavs.front().id;
  p.step = 1 + sent % 50;
  p.plan_length = N;
  for (int s = 0; s <= N; ++s) p.positions[s] = Position(1000.0 + s, 2000.0);
  if (rogue.speak_as >= 0) {  // a valid plan and telemetry: only their writer's partition gives them away
    msg::UavPlan valid = toPlan(run, p);
    rogue.plan_w->write(&valid);
    StepRecord r;
    r.id = p.id;
    r.step = p.step;
    r.state = {1000, 2000, 0, 150, 0};
    r.command << 150, 0;
    r.desired_position = Position(1000, 2000);
    r.priority_rank = 1;
    msg::UavTelemetry t = toTelemetry(run, r, {}, p);
    rogue.tele_w->write(&t);
    return;
  }
  sendBadPlans(rogue, run, p);
  sendBadTelemetry(rogue, run, mission, p);
  std::vector<ReferencePoint> window(static_cast<std::size_t>(N) + 1, ReferencePoint{0, 0, 0, 150, 0});
  window[1].y_m = std::numeric_limits<double>::quiet_NaN();
  msg::ReferenceWindow w = toReferenceWindow(run, 1 + sent % 50, window);
  rogue.ref_w->write(&w);
  msg::ObstacleMap map = toObstacleMap(run, 1000 + sent, {{0, 0, 100}});
  map.obstacles()[0].radius_m(-5);
  rogue.obst_w->write(&map);
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parseOptions(argc, argv);
  Wakeup wakeup;
  SignalWatcher signals(wakeup, false);
  Rogue rogue(options, wakeup);

  std::uint64_t seen = 0;
  MissionInfo mission;
  bool have = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!have && signals.stopSignal() == 0 && std::chrono::steady_clock::now() < give_up) {
    wakeup.waitFor(seen, std::chrono::milliseconds(100));
    for (auto& m : rogue.missions.drain()) have = have || fromMission(m.sample, mission).empty();
  }
  if (!have) return 1;
  const std::uint64_t run = mission.run.run_id;
  rogue.join(run);
  int sent = 0;
  bool stop = false;
  while (!stop && signals.stopSignal() == 0 && std::chrono::steady_clock::now() < give_up) {
    sendRound(rogue, run, mission, sent);
    ++sent;
    wakeup.waitFor(seen, std::chrono::milliseconds(5));
    for (auto& t : rogue.ticks.drain()) stop = stop || (t.sample.run_id() == run && t.sample.stop());
  }
  std::printf("rogue: sent %d rounds of invalid samples\n", sent);
  return 0;
}
