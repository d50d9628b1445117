#pragma once
// The agent's protocol core: what one UAV waits for, when it steps and when it gives up, without
// DDS, threads or clocks. The DDS adapter (skein-agent) converts every sample it reads (but those
// whose header already says they are ignored: ofThisRun, takesStep, takesPlan) into common types
// and hands it in with the time it read it; it then asks next(now) what to do and does it:
// wait, create the mission's endpoints, run step k, end. Everything the protocol
// decides by time (the poll period, the plan timeout, the ground station's loss, the heartbeat,
// the realtime schedule) is decided here from the `now` passed in, so that a fake clock can
// drive it through every path.
//
// Lockstep equivalence with skein-sim: before step k the session holds every other UAV's plan
// stamped k-1, and beginStep(k) hands over the plans stamped <= k-1 sorted by (sender, stamp),
// as InProcessSimulation delivers step k-1's plans after every UAV has stepped k-1.
#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "skein/agent/ground_watch.hpp"
#include "skein/controller/neighbour.hpp"
#include "skein/model/now.hpp"
#include "skein/model/obstacle.hpp"
#include "skein/model/reference.hpp"
#include "skein/protocol/agent_identity.hpp"
#include "skein/protocol/agent_state.hpp"
#include "skein/protocol/invalid_samples.hpp"
#include "skein/protocol/notice.hpp"
#include "skein/protocol/rejected_writers.hpp"
#include "skein/protocol/sender_key.hpp"

namespace skein::agent {

// What the session needs of a received mission.
struct SessionConfig {
  std::uint64_t run_id = 0;
  std::string mission_id;
  std::vector<int> uav_ids;
  std::int64_t steps = 0;
  double dt_s = 0;
  bool realtime = false;
  double time_scale = 1;            // realtime: simulated seconds per wall second
  std::int64_t start_time_ns = 0;   // realtime: system time of step 0; 0 = not yet known
  bool relayed = false;             // plans ride on the lockstep ticks
  double plan_timeout_s = 2;        // lockstep: longest wait for a step's inputs
  double heartbeat_timeout_s = 3;   // the ground station not heard from for this long is lost
  std::uint32_t obstacle_revision = 1;  // the map revision the mission starts with
  // Non-empty: why this agent cannot fly the mission as given (its --qos communication model is
  // not the ground station's): the session then fails with it (kMissionRefused), so that no run
  // is flown, and labelled, with models that differ.
  std::string refusal;
};

struct StatusUpdate {
  AgentState state;
  std::string reason;
};

// Endpoints of other participants matched with this agent's (readiness).
struct Matching {
  int plan_writers = 0;
  int plan_readers = 0;
  int tick_writers = 0;
  int reference_writers = 0;
  int telemetry_readers = 0;
};

struct SessionCounters {
  std::uint64_t invalid_samples = 0;
  std::uint64_t missing_plans = 0;
  std::uint64_t late_steps = 0;
  std::uint64_t local_references = 0;
  std::uint64_t refused_plans = 0;  // valid plans from a participant other than the sender id's holder
  std::uint64_t rejected_samples = 0;  // control-plane samples not from the run's ground station, future stamps
};


// Why a run ends before its last step.
enum class EndReason {
  kStopSignal,       // SIGINT / SIGTERM to this agent
  kStoppedByGround,  // the ground station's stop tick before the last step
  kGroundLost,       // the ground station's silence or lost liveliness
  kNotInMission,     // this agent's id is not in the mission
  kIdTaken,          // another participant already flies this agent's UAV id in its run
  kMissionRefused,   // the mission's communication model is not this agent's (SessionConfig::refusal)
};

struct Decision {
  enum class Kind {
    kWait,          // nothing to do before until_steady_ns (earlier if a sample arrives)
    kStartMission,  // the mission is here: create its endpoints and the controller
    kReady,         // every endpoint matched, the obstacle map held
    kStartClock,    // realtime: step 0's system time is known (SessionConfig::start_time_ns)
    kResume,        // a restarted agent takes its UAV up again: from the held state, at `step`
    kStep,          // run `step` now: beginStep(step), the controller, endStep(step)
    kStepsDone,     // every step run; the session now waits for the stop
    kDone,          // the run is over
    kEnd,           // the run ends early: `end`, `message`
  };
  Kind kind = Kind::kWait;
  std::int64_t step = -1;
  std::int64_t until_steady_ns = 0;
  EndReason end = EndReason::kStopSignal;
  std::string message;
  static Decision of(Kind kind, std::int64_t step = -1) {
    Decision d;
    d.kind = kind;
    d.step = step;
    return d;
  }
};

// A tick as received, its reference window already converted (bad_reference: why it is not).
struct TickSample {
  SenderKey from;  // the writer's participant (unknown: not checked)
  std::uint64_t run_id = 0;
  std::int64_t step = 0;
  bool stop = false;
  std::string stop_reason;
  std::uint32_t obstacle_revision = 0;
  bool has_reference = false;
  std::vector<ReferencePoint> reference;
  std::string bad_reference;
};

// What a step gets: the neighbours' plans to hand to the controller in this order, the reference
// window (null: the session has none, compute it locally) and the obstacle map.
struct StepInputs {
  std::vector<NeighbourPlan> plans;
  const std::vector<ReferencePoint>* reference = nullptr;
  const std::vector<Obstacle>* obstacles = nullptr;
};

class AgentSession {
 public:
  static constexpr std::int64_t kPollNs = 200'000'000;         // longest sleep between looks
  static constexpr std::int64_t kFlushWaitNs = 10'000'000'000;  // for the stop after the last step
  static constexpr double kBeatBeforeMissionS = 0.5;

  // run_id: the run this agent was started for (--run-id): only that run's mission is taken.
  // Without one, the first valid mission heard, and from then on only that run.
  explicit AgentSession(int my_id, std::optional<std::uint64_t> run_id = std::nullopt);

  // Inputs. Samples of another run are ignored; `bad` (empty: valid) is what the conversion
  // found wrong with a sample: it is counted and logged once per topic and sender.
  bool hasMission() const { return have_mission_; }
  // The first valid mission (hasMission() false). False if this agent is not in it (the session
  // then ends with kNotInMission) or refuses it (kMissionRefused: FAILED in the mission's run,
  // with the refusal as its reason, so that the ground station ends the run with it).
  // `from`: the mission's writer, who is the run's ground station from then on (see expectGround).
  bool onMission(const SessionConfig& mission, Now now, const SenderKey& from = {});
  // Any mission once one is held: the same run's repeats carry the realtime start time.
  void onMissionAgain(std::uint64_t run_id, const std::string& mission_id, std::int64_t start_time_ns,
                      const SenderKey& from = {}, Now now = {});
  void onObstacleMap(std::uint64_t run_id, std::uint32_t revision, std::vector<Obstacle> obstacles,
                     const std::string& bad, const SenderKey& from = {}, Now now = {});
  void onReference(std::uint64_t run_id, std::int64_t step, std::vector<ReferencePoint> window,
                   const std::string& bad, const SenderKey& from = {}, Now now = {});
  // The run's control plane (mission, obstacle map, reference, ticks, stop) is taken from one
  // participant only: --ground, else the mission's writer; after half a heartbeat timeout of its
  // silence mid-run, from the next one to speak (a --resume). AgentOrigins holds the rule.
  void expectGround(const SenderKey& ground) { origins_.expectGround(ground); }
  const SenderKey& ground() const { return origins_.ground(); }
  const std::vector<RejectedWriter>& rejectedWriters() const { return origins_.rejected().list(); }
  // True when the tick is one of a step still to come, and the first of that step (its relayed
  // plans go to onPlan next; a tick repeated for a rejoining agent is taken once).
  bool onTick(TickSample tick, Now now);
  // The ground station's last telemetry of this UAV (its step `last_step`), held for a restart:
  // before its first step the agent takes the UAV up from it (kResume) at step last_step + 1
  // (lockstep: where the barrier waits) or at the step then due (realtime: the steps missed
  // are gone). Until it has it, an agent that finds its run under way does not step.
  // True when taken (the adapter keeps that state); the held state is the ground station's.
  bool onResume(std::uint64_t run_id, std::int64_t last_step, const SenderKey& from = {}, Now now = {});
  enum class PlanVerdict { kIgnored, kInvalid, kRefused, kDeferred, kAccepted };
  // kIgnored: another run's, or this agent's own. `from`: unknown for relayed plans (the ground
  // station checked them). held: the ground station's plan for a lost UAV (held_plan.hpp), no
  // claim on its id. A plan stamped after the step in flight (lockstep: the next step or the
  // newest tick; realtime: the step due at `now` plus one, unless now.system_ns is 0) is
  // kRefused and binds nothing. Whose plans count, kRefused and kDeferred: PlanSenders
  // (agent_identity.hpp); deferred, since a neighbour that got a tick first may send its plan
  // before this agent's tick comes, and it would never come again.
  PlanVerdict onPlan(std::uint64_t run_id, int sender, const NeighbourPlan& plan, const std::string& bad,
                     const SenderKey& from = {}, bool held = false, Now now = {});
  // A neighbour's UAV id is free again (the ground station released it with its held state, or
  // its holder's plan writer is gone): the newest contender's refused plans are taken, and the
  // next valid plan binds it. In lockstep mission time stands still while the barrier waits, so
  // this, not the stale-holder rule, is how a restarted agent's plans are taken.
  void onUavReleased(std::uint64_t run_id, int id, const SenderKey& from = {}, Now now = {});
  void onPlanWriterGone(const SenderKey& from);
  // What the adapter checks on a sample's header before converting it: a sample these reject is
  // one the matching on* call would ignore unread (nothing counted, nothing logged).
  bool ofThisRun(std::uint64_t run_id) const { return have_mission_ && run_id == mission_.run_id; }
  // A reference window (on its own or on a tick) for a step still to come.
  bool takesStep(std::uint64_t run_id, std::int64_t step) const { return ofThisRun(run_id) && step >= next_step_; }
  // A neighbour's plan: this run's, and not this agent's own.
  bool takesPlan(std::uint64_t run_id, int sender) const { return ofThisRun(run_id) && sender != my_id_; }
  // The run id this agent's status carries: its mission's, else the one it was started for, else 0.
  std::uint64_t statusRunId() const { return have_mission_ ? mission_.run_id : wanted_run_.value_or(0); }
  // Before its first step an agent gives its id up (kIdTaken) to a live claimant in its run that
  // has flown a step or has the lower key (AgentOrigins::idTakenBy); after it, it keeps the id
  // and the ground station refuses the other. The adapter passes its key, the claims and their loss.
  void setSelf(const SenderKey& self) { origins_.setSelf(self); }
  bool watchesClaims() const { return !fatal_ && next_step_ == 0; }
  void onClaim(const Claim& c) { origins_.onClaim(c); }
  // Another UAV's status in this run, before this agent's first step, binds its id to the
  // writer (the lower key wins a tie), so that an outsider's plan in its name cannot take it first.
  void onPeerStatus(int id, const Claim& c);
  void onClaimGone(const SenderKey& from) { origins_.onClaimGone(from); }
  // The ground station's liveliness (alive writers of its tick topic).
  void onGroundLiveliness(int alive_count, Now now);
  // Hold window (--ground-timeout-s): a silent ground station is lost only after this long (at
  // least the mission's heartbeat_timeout_s). Meanwhile a lockstep agent just waits for the next
  // tick, from whichever ground station sends it: one restarted with --resume takes the run up.
  void holdForGround(double s) { ground_watch_.hold(s); }
  void onStopSignal(const std::string& name);  // "SIGINT" / "SIGTERM"
  bool awaitsPeers() const { return phase_ == Phase::kPreparing; }
  void setMatching(const Matching& m) { matching_ = m; }
  void invalid(const std::string& topic, int sender, const std::string& why);
  // Time passes: the loss timers.
  void advance(Now now);

  // Answers.
  Decision next(Now now);
  StepInputs beginStep(std::int64_t k, Now now);
  void endStep(std::int64_t k);
  // A status to publish now (a new state, or the heartbeat is due); marks it sent.
  std::optional<StatusUpdate> takeStatus(Now now);
  std::vector<Notice> takeNotices();

  // For a step taken in a reader listener (lockstep's hot path): the next step when everything
  // it needs is here, before any timeout.
  std::optional<std::int64_t> readyStep() const;
  bool mustEnd() const;
  bool allStepsRun() const { return have_mission_ && next_step_ >= mission_.steps; }
  // Relayed: the tick of the next step is here without some UAV's plan, which never comes.
  bool relayedPlanMissing() const;

  const SessionConfig& mission() const { return mission_; }
  std::int64_t nextStep() const { return next_step_; }
  bool stopReceived() const { return stop_reason_.has_value(); }
  SessionCounters counters() const;
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  AgentState state() const { return state_; }

 private:
  enum class Phase { kWaitingMission, kPreparing, kWaitingStart, kRunning, kFlushing, kFinished, kEnded };
  std::optional<Decision> endDecision();
  void releasePlanSender(int id, const std::string& why);
  // onPlan's parts: what is wrong with a plan (empty: nothing), and a plan taken.
  std::string planFault(int sender, const NeighbourPlan& plan, const std::string& bad) const;
  PlanVerdict accept(int sender, const NeighbourPlan& plan);
  // Lockstep: the deferred plans of the steps ticked up to now.
  void takeDeferredPlans(Now now);
  std::optional<Decision> idTaken();
  Decision readiness(Now now);
  Decision lockstepStep(Now now);
  Decision realtimeStep(Now now);
  std::optional<Decision> resume(Now now);
  // Realtime: ready only after step 0's time (the run began without it): a restarted agent,
  // which waits for its UAV's held state rather than fly from the initial one.
  bool underWayWithoutUs();
  Decision wait(Now now, std::optional<std::int64_t> deadline_ns = std::nullopt) const;
  bool stepReady(std::int64_t k) const;
  bool obstaclesFor(std::int64_t k) const;
  bool allPlansSeen(std::int64_t k) const;
  void countMissingPlans(std::int64_t k);
  void setState(AgentState s, const std::string& reason = {});
  void notice(Notice::Level level, std::string text);
  // Origin checks (session_origin.cpp): true when the sample may be taken.
  bool fromGround(const SenderKey& from, const std::string& topic, Now now);
  bool stampInBounds(const NeighbourPlan& plan, const SenderKey& from, Now now);
  void reject(const SenderKey& from, const std::string& topic, const std::string& reason) {
    origins_.reject(from, topic, reason, notices_);
  }
  std::int64_t timeoutNs(double s) const { return static_cast<std::int64_t>(s * 1e9); }

  int my_id_;
  std::optional<std::uint64_t> wanted_run_;
  // Identity (common/protocol): the control plane's participant, the claims of this id, whose
  // plans count for the others.
  AgentOrigins origins_;
  PlanSenders<NeighbourPlan> plan_senders_;
  std::int64_t newest_tick_ = -1;             // lockstep: the newest tick's step
  std::int64_t statuses_wait_since_ns_ = -1;  // readiness: since when the peers' statuses are awaited
  Phase phase_ = Phase::kWaitingMission;
  bool have_mission_ = false;
  SessionConfig mission_;
  std::optional<Decision> fatal_;  // kNotInMission
  std::optional<std::string> stop_signal_;
  std::optional<std::string> stop_reason_;

  std::vector<Obstacle> obstacles_;
  std::uint32_t obstacle_revision_ = 0;
  bool have_obstacles_ = false;
  std::map<std::int64_t, std::uint32_t> ticks_;  // lockstep: step -> obstacle revision
  std::map<std::int64_t, std::vector<ReferencePoint>> references_;
  std::vector<NeighbourPlan> pending_;  // received, not yet handed to the controller
  std::vector<NeighbourPlan> later_plans_;  // beginStep's buffer for those still to wait
  std::map<int, std::int64_t> seen_;    // highest stamp seen per sender
  std::int64_t next_step_ = 0;
  std::optional<std::int64_t> resume_from_;  // the held state's step (onResume)
  bool resumed_ = false;
  bool late_start_ = false;
  bool under_way_noticed_ = false;
  std::optional<std::int64_t> deadline_step_;  // lockstep: the step deadline_ns_ is for
  std::int64_t deadline_ns_ = 0;
  std::int64_t flush_deadline_ns_ = 0;
  int missing_logged_ = 0;

  Matching matching_;
  int last_plan_writers_ = -1, last_plan_readers_ = -1;  // readiness progress last reported
  std::string last_waiting_for_;

  // The ground station's liveliness and heartbeats (advance()).
  GroundWatch ground_watch_;

  AgentState state_ = AgentState::kWaitingMission;
  std::string state_reason_;
  bool status_pending_ = true;
  std::int64_t status_sent_ns_ = 0;

  SessionCounters counters_;
  InvalidSamples invalid_;
  std::set<std::uint64_t> ignored_missions_;
  Notices notices_;
};

}  // namespace skein::agent
