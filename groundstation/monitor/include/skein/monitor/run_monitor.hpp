#pragma once
// The ground station's protocol core: who is waited for, when a lockstep step may be ticked,
// which plans ride on a tick, when a UAV counts as lost and when the run is over, without DDS,
// threads or clocks. The DDS adapter (skein-ground) converts every sample it reads into the
// inputs below and hands them in with the time it read them; it then asks next(now) what to do
// and does it: wait, publish an obstacle map, tick step k, publish a reference, end. Every
// decision by time (start-up timeout, step timeout, silence, the realtime schedule, the
// heartbeat) is made here from the `now` passed in, so that a fake clock can drive it.
//
// Lockstep equivalence with skein-sim: tick k goes out only once every UAV's telemetry of step
// k-1 is in, and (relayed plans) carries exactly the plans those samples carried.
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "skein/eval/metrics.hpp"
#include "skein/model/now.hpp"
#include "skein/protocol/agent_state.hpp"
#include "skein/protocol/ground_identity.hpp"
#include "skein/protocol/invalid_samples.hpp"
#include "skein/protocol/notice.hpp"
#include "skein/protocol/rejected_writers.hpp"
#include "skein/protocol/sender_key.hpp"

namespace skein::ground {

struct MonitorConfig {
  std::vector<int> uav_ids;  // the roster, in the mission's order
  std::int64_t steps = 0;
  double dt_s = 0;
  bool realtime = false;
  double time_scale = 1;           // realtime: simulated seconds per wall second
  bool relayed = false;            // ticks carry the plans (lockstep only)
  double timeout_s = 30;           // for every agent to appear and be ready
  double step_timeout_s = 10;      // for one step's telemetry (realtime: the lag allowed)
  double heartbeat_timeout_s = 3;  // an agent not heard from for this long is lost
  // How long a lost UAV is waited for to rejoin (a restarted agent of its id) before the run
  // fails naming it; 0: a lost UAV ends the run at once.
  double rejoin_timeout_s = 0;
  std::vector<std::int64_t> obstacle_update_steps;  // ascending: each map applies from its step
};

// An AgentStatus as received.
struct StatusSample {
  SenderKey from;  // the participant that wrote it
  int id = 0;
  std::uint64_t run_id = 0;  // 0: the agent holds no mission yet
  AgentState state = AgentState::kWaitingMission;
  std::string reason;
  std::int64_t step = -1;
  int pid = 0;
  std::string host;
  int plan_writers = 0, plan_readers = 0;
  std::vector<std::uint32_t> delivery_counts;  // its plan delivery latency histogram
  std::uint64_t delivery_count = 0;
  double delivery_max_us = 0;
  std::string bad;  // why the sample is not valid (skein::dds::checkStatus); empty when it is
};

// A plan to relay: the one carried by UAV `id`'s telemetry of `step`. The adapter keeps the
// plans themselves (as received, so that it relays them bit for bit); the protocol needs only
// which ones go out.
struct RelayedPlan {
  int id = 0;
  std::int64_t step = -1;
};

// A UavTelemetry as received, converted and checked (bad: why it is not valid, the plan it
// carries included; empty if it is).
struct TelemetrySample {
  SenderKey from;  // the participant that wrote it
  std::uint64_t run_id = 0;
  int id = 0;
  std::string bad;
  StepRecord record;
};

// Endpoints of the agents matched with the ground station's (readiness).
struct GroundMatching {
  int tick_readers = 0;
  int reference_readers = 0;
  int telemetry_writers = 0;
};

struct RunDecision {
  enum class Kind {
    kWait,        // nothing to do before until_steady_ns (earlier if a sample arrives)
    kReady,       // every agent ready: the steps begin
    kStartClock,  // realtime: step 0 is at start_system_ns; republish the mission with it
    kObstacles,   // publish obstacle update `update` (an index into obstacle_update_steps)
    kTick,        // lockstep: tick `step`, with `plans` (relayed)
    kReference,   // realtime: publish the reference window of `step`
    kHoldState,   // publish UAV `uav`'s last accepted telemetry durably: a restarted agent resumes from it
    kRetick,      // lockstep: repeat the tick of the step in flight (a rejoined agent has not had it)
    kHeldPlan,    // realtime: publish lost UAV `uav`'s held plan of `step` (held_plan.hpp) for its neighbours
    kDone,        // every UAV's telemetry of every step is in
    kFail,        // the run ends early: failure()
  };
  Kind kind = Kind::kWait;
  std::int64_t step = -1;
  std::size_t update = 0;
  int uav = -1;  // kHoldState, kHeldPlan
  std::int64_t until_steady_ns = 0;
  std::int64_t start_system_ns = 0;
  std::vector<RelayedPlan> plans;
};

struct RunFailure {
  std::string reason;
  // Refused: another ground station holds this run id. Nothing of the run is this one's: it
  // must not stop the run (its stop tick would reach the other one's agents).
  bool refused = false;
  std::vector<int> lost_ids;     // agents lost during the run
  std::vector<int> missing_ids;  // agents that never appeared, or that are rows short at the end
};

// What the monitor keeps of one UAV.
struct UavRecord {
  int id = 0;
  bool appeared = false;
  AgentState state = AgentState::kWaitingMission;
  std::string reason;
  int pid = 0;
  std::string host;
  int plan_writers = 0, plan_readers = 0;
  std::int64_t last_step = -1;
  std::int64_t received = 0;  // distinct steps with telemetry
  std::int64_t skipped = 0;   // steps missed in an outage (realtime): no row will come
  std::vector<char> got;      // per step: kNone, kGot or kSkipped
  std::int64_t heard_ns = 0;  // steady time of its last status or telemetry
  std::vector<std::uint32_t> delivery_counts;
  std::uint64_t delivery_count = 0;
  double delivery_max_us = 0;
  // Lost and awaited back (rejoin_timeout_s > 0): since lost_ns; rejoining once a new holder
  // speaks for it, until its first telemetry.
  bool lost = false;
  bool rejoining = false;
  std::int64_t lost_ns = 0;
  std::int64_t silent_ns = 0;  // its last sign of life before it was lost
  std::int64_t back_ns = 0;    // when it began to rejoin
};
inline constexpr char kNone = 0, kGot = 1, kSkipped = 2;

// A UAV lost and (maybe) back: the steps it was away for.
struct Outage {
  int id = 0;
  std::int64_t lost_at_step = 0;       // the first step without its telemetry
  std::int64_t rejoined_at_step = -1;  // the step of its first telemetry after it (-1: not back)
  std::int64_t steps_missing = 0;      // steps with no row of it (lockstep: 0, the barrier waited)
  double outage_s = 0;                 // its last sign of life before the loss to its first telemetry back
  std::string cause;
};

// Resumed (realtime): rows of UAV `id`, steps from_step..to_step, that no ground station took:
// flown while none listened and gone from the agent's telemetry history (KEEP_LAST) before the
// resumed one read it. They will never come: their steps are complete without them.
struct GroundGap {
  int id = 0;
  std::int64_t from_step = 0;
  std::int64_t to_step = 0;  // inclusive
};

// Realtime: steps for which a UAV's slot was held for its neighbours (its last plan continued,
// kHeldPlan) because its telemetry lagged the clock (a host cut off, an agent stalled) or it
// was lost, and the step of its first telemetry past them: what a link fault cost.
struct HeldSlot {
  int id = 0;
  std::int64_t from_step = 0;       // the first step flown by its neighbours on its held plan
  std::int64_t to_step = 0;         // the last one
  std::int64_t back_at_step = -1;   // its first telemetry of a later step (-1: never back)
};

class RunMonitor {
 public:
  static constexpr std::int64_t kPollNs = 100'000'000;  // longest sleep between looks
  // The realtime lead: step 0 this long after the agents are ready (at least), in periods.
  static constexpr double kLeadPeriods = 2;
  // Realtime: a UAV whose telemetry lags the clock by more steps than this has its slot held
  // for its neighbours (kHeldPlan) until it is heard again.
  static constexpr std::int64_t kHoldLagSteps = 4;

  RunMonitor(MonitorConfig config, std::uint64_t run_id, Now now);

  // Inputs. onStatus is true when the sender holds the UAV in this run (the adapter then watches
  // that writer's liveliness); false: another run's, not a roster UAV's, a status without a
  // mission yet, or one from a participant refused because another one holds the id.
  // An invalid status (bad) is counted and dropped: it is not even a sign of life.
  bool onStatus(const StatusSample& s, Now now);
  // An agent's status writer lost its liveliness (the adapter maps writers to the ids onStatus
  // accepted). Only the holder's loss counts; the id is then released: a participant that
  // claims it later binds it (the way back in for a restarted agent).
  void onLivelinessLost(int id, const SenderKey& from, Now now);
  // kRefused: valid, but from a participant other than the UAV's holder (dropped, counted).
  enum class TelemetryVerdict { kIgnored, kInvalid, kDuplicate, kRefused, kAccepted };
  TelemetryVerdict onTelemetry(TelemetrySample s, Now now);
  void onChildExit(int id, int pid, const std::string& how, bool success, Now now);
  void onStopSignal(const std::string& name);  // "SIGINT" / "SIGTERM"
  // Another participant's mission for this run id: a second ground station of the run. Before
  // step 0 this one gives way (fails, refused); from step 0 on it keeps the run (the other one
  // gives way) and warns once. after_ours: the other mission was written after this ground
  // station's (its source timestamp): the run is this one's, whose writers the agents are bound
  // to; the other mission is a copy (an outsider's forgery or a latecomer) and is counted as a
  // rejected writer.
  void onOtherGround(const SenderKey& who, const std::string& mission_id, bool after_ours = false);
  // A ground station restarted with --resume: the steps before `steps_logged` are in log.csv
  // (every UAV's row), the agents kept flying. Called before any input. The first tick is that
  // of step steps_logged; the agents' telemetry of the steps they flew meanwhile (their writers'
  // durable history, at most steps_logged + 1: the lost ground station ticked at most one step
  // past its log) is taken as it comes, and a tick an agent already flew it ignores. Telemetry
  // of a step in log.csv is kDuplicate; with relayed plans that of its last step is kept for the
  // plans the first tick carries (the adapter keeps the plan of a duplicate too).
  // Realtime (start_system_ns: step 0's time, from run_status.json): the agents flew on by the
  // clock meanwhile. Their history arrives oldest first, so a UAV's first telemetry after the
  // resume, of step k, says its rows from the log's end to k - 1 are gone (groundGaps); until it
  // comes its slot is not held and it is not lagging (it has step_timeout_s from the start).
  // The references resume at the step due, the obstacle updates due meanwhile go out at once.
  // respawned (a --spawn run: its agents died with their ground station and are started again):
  // nobody flew meanwhile. Every UAV's held state (its row of the log's last step) goes out first
  // (kHoldState), the agents rejoin from it at step steps_logged; relayed, the first tick carries
  // the held plans of step steps_logged - 1 (the adapter makes them); realtime, the clock starts
  // again (kStartClock) so that step steps_logged is due after the lead: mission time stood still.
  void resume(std::int64_t steps_logged, std::optional<std::int64_t> start_system_ns = std::nullopt,
              bool respawned = false);
  bool resumed() const { return resumed_from_.has_value(); }
  // The first step this ground station ticked that was not flown yet (nullopt: none yet).
  // Realtime: the step due by the clock when the resumed steps began.
  std::optional<std::int64_t> resumedAtStep() const { return resumed_at_; }
  // Rows lost while no ground station listened (realtime), in the order they were found.
  const std::vector<GroundGap>& groundGaps() const { return ground_gaps_; }
  // Rows of the steps from the log's end to resumedAtStep() taken from the agents' telemetry
  // history (flown while no ground station listened, recovered).
  std::int64_t rowsRecovered() const;
  // The adapter could not carry out an answer: the run ends with `why`.
  void abort(const std::string& why) { fail(why); }
  void setMatching(const GroundMatching& m) { matching_ = m; }
  // Time passes: the silence of agents.
  void advance(Now now);

  // Answers.
  RunDecision next(Now now);
  // Our heartbeat is due (no tick went out for a sixth of the heartbeat timeout); marks it sent.
  bool takeHeartbeat(Now now);
  std::vector<Notice> takeNotices();

  const std::optional<RunFailure>& failure() const { return failure_; }
  bool running() const { return phase_ != Phase::kStartup; }
  bool ended() const { return failure_.has_value() || phase_ == Phase::kDone; }
  std::int64_t stepInFlight() const { return cur_step_; }
  std::int64_t stepsDone() const;  // for the progress line
  // The steps before this one have every UAV's telemetry: their rows can go to log.csv (in
  // realtime rows arrive out of step order; a UAV that lags past the step timeout ends the run).
  std::int64_t completeSteps() const { return complete_steps_; }
  // The accepted telemetry records so far, in the order they came.
  const std::vector<StepRecord>& records() const { return records_; }
  // After the stop: every agent that appeared and is not lost has sent its final state.
  bool finalStatusesIn() const;
  const std::vector<UavRecord>& uavs() const { return uavs_; }
  const std::vector<double>& stepLatenciesUs() const { return round_trip_us_; }
  std::uint64_t invalidSamples() const { return invalid_.total(); }
  const std::map<std::string, std::uint64_t>& invalidBySource() const { return invalid_.bySource(); }
  const std::vector<RefusedClaim>& refusedClaims() const { return origins_.refused(); }
  // Who flies which UAV id: the participant bound at first contact (its first status or
  // telemetry of this run), then the only one whose samples count for the id.
  const GroundOrigins& origins() const { return origins_; }
  // Telemetry stamped ahead of the step in flight (lockstep: the tick out; realtime: the step due
  // by the clock, plus one), missions of this run written after ours: per writer and topic.
  const std::vector<RejectedWriter>& rejectedWriters() const { return origins_.rejected().list(); }
  // Every loss in the run, in order, and whether and when its UAV came back.
  const std::vector<Outage>& outages() const { return outages_; }
  // Every held slot of the run (realtime), in order.
  const std::vector<HeldSlot>& heldSlots() const { return held_slots_; }
  // The telemetry records, ordered by step and roster index (takes them).
  std::vector<StepRecord> takeRecords();

 private:
  enum class Phase { kStartup, kSteps, kDone };
  RunDecision startup(Now now);
  RunDecision lockstep(Now now);
  RunDecision realtime(Now now);
  std::optional<RunDecision> heldPlanDue(double k_now);
  void heldSlotBack(const UavRecord& u, std::int64_t step);  // its telemetry of `step` is in
  RunDecision wait(Now now, std::int64_t until_ns) const;
  RunDecision tick(std::int64_t k, Now now);
  std::string notReadyReason() const;
  bool allReady() const;
  bool stepComplete(std::int64_t k) const;
  bool owes(const UavRecord& u) const { return u.received + u.skipped < config_.steps; }
  void fail(const std::string& why, int lost_id = -1);
  // A UAV is lost: the run fails (rejoin_timeout_s 0) or waits for it to come back.
  void lose(UavRecord& u, const std::string& why, Now now);
  // A new holder speaks for a lost UAV; its first telemetry after it ends the outage.
  void rejoined(UavRecord& u, Now now);
  void backWith(UavRecord& u, std::int64_t step, Now now);
  // A lost UAV not back within rejoin_timeout_s fails the run; the earliest such deadline.
  std::optional<std::int64_t> rejoinDeadline(Now now);
  bool awaitingRejoin() const;
  void invalid(int sender, const std::string& why, const char* kind = "telemetry");
  // Binds `from` to u at first contact; false (counted, named once) when another holds it.
  bool claim(UavRecord& u, const SenderKey& from, int pid, const std::string& host);
  // The newest step telemetry may be stamped with now (nullopt: no bound, a resumed start).
  std::int64_t newestStampAllowed(Now now) const;
  void notice(Notice::Level level, std::string text) { notices_.add(level, std::move(text)); }
  UavRecord* find(int id);
  std::int64_t ns(double s) const { return static_cast<std::int64_t>(s * 1e9); }
  double periodS() const { return config_.dt_s / config_.time_scale; }

  MonitorConfig config_;
  std::uint64_t run_id_;
  std::vector<UavRecord> uavs_;
  std::vector<StepRecord> records_;
  std::vector<RelayedPlan> relay_;  // per roster index: its telemetry of the step in flight (step -1: none)
  GroundMatching matching_;
  Phase phase_ = Phase::kStartup;
  std::optional<RunFailure> failure_;
  std::int64_t startup_deadline_ns_;
  std::int64_t last_tick_ns_;          // any tick, heartbeats included
  std::int64_t cur_step_ = -1;         // lockstep: the step whose tick is out
  std::int64_t complete_steps_ = 0;    // completeSteps()
  std::int64_t tick_ns_ = 0;           // lockstep: when it went out
  std::optional<std::int64_t> pending_tick_;  // lockstep: the step to tick once its maps are out
  std::size_t next_update_ = 0;        // obstacle updates published
  std::optional<std::int64_t> start_system_ns_;  // realtime: step 0
  std::int64_t published_reference_ = -1;
  // Resumed (run_monitor_resume.cpp): the steps in log.csv; the first step ticked not yet flown;
  // relayed, per (roster index, step), telemetry taken ahead of the step in flight.
  std::optional<std::int64_t> resumed_from_;
  std::optional<std::int64_t> resumed_at_;
  std::set<std::pair<std::size_t, std::int64_t>> early_plans_;
  bool relayPlansIn(std::int64_t k) const;  // every UAV's plan of step k - 1 is held
  void resumedTick(std::int64_t k);         // before tick k goes out
  RunDecision awaitRelayPlans(std::int64_t k, Now now);
  TelemetryVerdict resumedLogged(UavRecord& u, std::int64_t k);  // telemetry of a step in log.csv
  // Realtime, per roster index: no telemetry since the resume yet, its history coming, caught up.
  static constexpr char kNothingYet = 0, kCatchingUp = 1, kCaughtUp = 2;
  std::vector<char> resume_wait_;
  std::vector<GroundGap> ground_gaps_;
  std::int64_t clock_back_steps_ = 0;  // realtime, respawned: step steps_logged is due after the lead
  void resumedFirst(UavRecord& u, std::int64_t k, Now now);  // its telemetry of step k
  // Realtime, resumed: the step due when the steps begin (references from there).
  void resumedRealtimeStart(double k_now);
  // True while u has sent nothing since the resume (it is not lagging then); one still silent
  // step_timeout_s after the steps began fails the run.
  bool resumedSilence(const UavRecord& u, Now now);
  std::vector<double> round_trip_us_;  // lockstep: tick -> the step's last telemetry
  InvalidSamples invalid_;
  GroundOrigins origins_;
  std::vector<Outage> outages_;
  std::vector<int> hold_state_;         // kHoldState decisions due
  std::int64_t retick_ns_ = 0;          // lockstep: the last repeat of the tick in flight
  std::vector<std::int64_t> held_plan_step_;  // realtime, per roster index: its last held plan's step
  std::vector<HeldSlot> held_slots_;
  Notices notices_;
};

}  // namespace skein::ground
