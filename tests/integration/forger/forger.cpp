// skein_forger's forgeries (forger.hpp): each round writes the samples of one forgery, stamped
// from the step in flight it sees (lockstep: the newest tick; realtime: the mission's clock).
#include "forger.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "skein/dds/profiles.hpp"
#include "skein/dds/topics.hpp"

namespace skein::forger {

using namespace skein::dds;

namespace {

std::int64_t systemNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

Forger::Forger(const Options& o, Wakeup& wakeup) : o_(o), missions_(wakeup), ticks_(wakeup) {
  loadProfileFile(o.dds_file, "--dds");
  loadQosFiles(o.qos_file);
  dds_ = std::make_unique<Participant>(o.domain, o.dds_file);
  auto* mission_t = dds_->topic<msg::MissionPubSubType>(kMissionTopic);
  dds_->reader(mission_t, kMissionProfile, &missions_);
  if (o.forgery == Forgery::kMission) mission_w_ = dds_->writer(mission_t, kMissionProfile);
  if (o.forgery == Forgery::kStatus) {
    dds_->speakAs(o.as_id >= 0 ? o.as_id : 99);
    status_w_ = dds_->writer(dds_->topic<msg::AgentStatusPubSubType>(kStatusTopic), kStatusProfile, nullptr, {},
                             Scope::kUav);
  }
}

bool Forger::awaitMission(const std::function<bool()>& go_on) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(o_.give_up_s);
  while (go_on() && std::chrono::steady_clock::now() < give_up) {
    for (auto& m : missions_.drain())
      if (fromMission(m.sample, mission_).empty()) {
        raw_mission_ = m.sample;
        start_time_ns_ = m.sample.start_time_ns();
        join();
        return true;
      }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

void Forger::join() {
  const std::uint64_t run = mission_.run.run_id;
  dds_->joinRun(run);
  const Scope r = Scope::kRun;
  auto* tick_t = dds_->topic<msg::StepTickPubSubType>(kTickTopic);
  dds_->reader(tick_t, kTickProfile, &ticks_, {}, r);
  switch (o_.forgery) {
    case Forgery::kObstacles:
      obstacles_w_ = dds_->writer(dds_->topic<msg::ObstacleMapPubSubType>(kObstaclesTopic), kObstaclesProfile,
                                  nullptr, {}, r);
      break;
    case Forgery::kStop: tick_w_ = dds_->writer(tick_t, kTickProfile, nullptr, {}, r); break;
    case Forgery::kTelemetry:
      telemetry_w_ = dds_->writer(dds_->topic<msg::UavTelemetryPubSubType>(kTelemetryTopic), kTelemetryProfile,
                                  nullptr, {}, r);
      break;
    case Forgery::kPlan:
      plan_w_ = dds_->writer(dds_->topic<msg::UavPlanPubSubType>(kPlanTopic), kPlanProfile, nullptr, {}, r);
      break;
    case Forgery::kMission:
    case Forgery::kStatus: break;
  }
}

bool Forger::runStopped() {
  const SenderKey self = dds_->key();
  for (auto& t : ticks_.drain()) {
    if (t.sample.run_id() != mission_.run.run_id || senderOf(t.publication) == self) continue;
    newest_tick_ = std::max(newest_tick_, t.sample.step());
    stopped_ = stopped_ || t.sample.stop();
  }
  for (auto& m : missions_.drain())
    if (m.sample.run_id() == mission_.run.run_id && m.sample.start_time_ns() > 0)
      start_time_ns_ = m.sample.start_time_ns();
  return stopped_;
}

// Lockstep: the newest tick's step. Realtime: the step due by the mission's clock.
std::int64_t Forger::stepInFlight() const {
  if (!mission_.run.realtime) return newest_tick_;
  if (start_time_ns_ == 0) return -1;
  const double period_s = mission_.controller.dt_s / mission_.run.time_scale;
  return static_cast<std::int64_t>(std::floor(static_cast<double>(systemNowNs() - start_time_ns_) * 1e-9 / period_s));
}

void Forger::sendRound(int round) {
  // One forgery each 0.1 s: a flood faster than the readers take samples would push the real ones
  // out of their histories (docs/security.md, run integrity without DDS Security), which is no forgery.
  if (round % 20 != 0) return;
  switch (o_.forgery) {
    case Forgery::kObstacles: forgedObstacles(round); break;
    case Forgery::kStop: forgedTicks(); break;
    case Forgery::kTelemetry: forgedTelemetry(); break;
    case Forgery::kPlan: forgedPlans(); break;
    case Forgery::kMission:
      if (round == 0) forgedMission();
      break;
    case Forgery::kStatus: status_readers_ = std::max(status_readers_, matchedReaders(status_w_)); break;
  }
  if (round == 0 && !o_.ready_file.empty()) std::ofstream(o_.ready_file) << "forged\n";
}

// The run's mission, copied and shortened to half its steps: an agent that took it would fly
// another run under the same id.
void Forger::forgedMission() {
  msg::Mission m = raw_mission_;
  m.steps(std::max<long long>(1, m.steps() / 2));
  mission_w_->write(&m);
  ++sent_;
}

// A newer revision without obstacles: the UAVs would fly through them.
void Forger::forgedObstacles(int round) {
  msg::ObstacleMap map = toObstacleMap(mission_.run.run_id, 1000 + static_cast<std::uint32_t>(round), {});
  obstacles_w_->write(&map);
  ++sent_;
}

// A stop blaming UAV 1, and the tick of the next step (without its reference) before its time.
void Forger::forgedTicks() {
  msg::StepTick stop;
  stop.run_id(mission_.run.run_id);
  stop.step(stepInFlight());
  stop.stop(true);
  stop.reason("lost UAV 1");
  tick_w_->write(&stop);
  msg::StepTick early;
  early.run_id(mission_.run.run_id);
  early.step(stepInFlight() + 1);
  early.obstacle_revision(mission_.run.obstacle_revision);
  tick_w_->write(&early);
  sent_ += 2;
}

// UAV 1 (the first roster UAV) 5 km off its start: at the step in flight (racing its agent), or
// with --future later steps of the mission, 16 at once (more would push the agent's own samples
// out of the ground station's reader history, 32 per UAV: a flood, not a forgery), round the
// future steps burst after burst.
void Forger::forgedTelemetry() {
  const UavSpec& u = mission_.uavs.front();
  const int n = mission_.controller.planLength();
  const std::int64_t k = std::max<std::int64_t>(stepInFlight(), 0);
  std::int64_t first = k, last = k;
  if (o_.future) {
    const std::int64_t ahead = std::max<std::int64_t>(1, mission_.steps - k - 2);
    first = std::min<std::int64_t>(k + 2 + (sent_ / 16) % ahead, mission_.steps - 1);
    last = std::min<std::int64_t>(first + 15, mission_.steps - 1);
  }
  for (std::int64_t s = first; s <= last; ++s) {
    StepRecord r;
    r.id = u.id;
    r.step = s;
    r.t_s = static_cast<double>(s) * mission_.controller.dt_s;
    r.state = u.initial;
    r.state.x_m += 5000;
    r.command << r.state.speed_mps, 0;
    r.desired_position = Position(r.state.x_m, r.state.y_m);
    NeighbourPlan p;
    p.id = u.id;
    p.step = s;
    p.plan_length = n;
    for (int i = 0; i <= n; ++i) p.positions[i] = Position(r.state.x_m, r.state.y_m);
    msg::UavTelemetry t = toTelemetry(mission_.run.run_id, r, {}, p);
    telemetry_w_->write(&t);
    ++sent_;
  }
}

// A plan in UAV `as_id`'s name across the first roster UAV's path: at the step in flight, or with
// --future stamped up to 20 steps ahead of it.
void Forger::forgedPlans() {
  const int as = o_.as_id >= 0 ? o_.as_id : mission_.uavs.at(mission_.uavs.size() > 1 ? 1 : 0).id;
  const VehicleState& s0 = mission_.uavs.front().initial;
  const int n = mission_.controller.planLength();
  const std::int64_t k = std::max<std::int64_t>(stepInFlight(), 0);
  const std::int64_t last = std::min<std::int64_t>(o_.future ? k + 20 : k, mission_.steps - 1);
  for (std::int64_t stamp = o_.future ? k + 1 : k; stamp <= last; ++stamp) {
    NeighbourPlan p;
    p.id = as;
    p.step = stamp;
    p.plan_length = n;
    for (int i = 0; i <= n; ++i) {
      const double along_m = s0.speed_mps * mission_.controller.dt_s * static_cast<double>(stamp + i);
      p.positions[i] = Position(s0.x_m + along_m * std::sin(s0.heading_rad), s0.y_m + along_m * std::cos(s0.heading_rad));
    }
    msg::UavPlan m = toPlan(mission_.run.run_id, p, systemNowNs());
    plan_w_->write(&m);
    ++sent_;
  }
}

}  // namespace skein::forger
