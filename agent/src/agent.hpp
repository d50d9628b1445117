#pragma once
// skein-agent's DDS adapter: the entities of one UAV, the samples they read handed to the
// AgentSession (converted and validated), and the session's answers carried out: the mission's
// endpoints, the controller step (UavAgentCore), the plan, telemetry and status it publishes.
//
// Plans travel as the mission says (msg::PlanExchange): direct, on skein_plan from every agent to
// every other one; or relayed (lockstep only), inside the telemetry to the ground station, which
// hands every UAV's plan of step k-1 to every agent in tick k. Either way the agent treats a
// received plan alike (validated, then the emulated delay model of its --qos profile).
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "skein/agent/session.hpp"
#include "skein/dds/inbox.hpp"
#include "skein/dds/participant.hpp"
#include "skein/dds/signals.hpp"
#include "skein/dds/convert.hpp"
#include "skein/dds/latency.hpp"
#include "skein/protocol/exit_codes.hpp"
#include "skein/uav/uav.hpp"

namespace skein::agent {

struct Options {
  int id = -1;
  int domain = 0;
  std::string dds_file;
  std::string qos_file;
  std::string security_dir;  // --security: DDS Security from this directory's files ("": none)
  std::optional<std::uint64_t> run_id;  // join only this run (--run-id); else the first mission heard
  double ground_timeout_s = 0;  // --ground-timeout-s: hold this long for a silent ground station (0: none)
  std::optional<SenderKey> ground;  // --ground: the ground station's participant (GUID prefix)
  bool quiet = false;
};

inline std::int64_t systemNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Where a lockstep step's wall time goes, per step, in microseconds (logged at the end).
struct StepTimes {
  std::vector<double> dds, listener, wake, inputs, compute, publish;
  std::string text() const;
};

class Agent {
 public:
  Agent(const Options& opt, dds::Wakeup& wakeup, dds::SignalWatcher& signals);
  ~Agent();
  int run();  // the exit code

 private:
  using Clock = std::chrono::steady_clock;
  Now now() const;
  void createBaseEntities();
  void startMission();
  void startController();  // the delay model, the controller and the reference
  // Everything that arrived since the last call, into the session.
  void pump();
  std::string delayRefusal(const dds::MissionInfo& info) const;  // "" when --qos models the mission's
  void handleMission(const msg::Mission& m, const SenderKey& from, Now now);
  void takeObstacleMaps(Now now);
  void handleTick(const dds::Inbox<msg::StepTick>::Item& item, Now now);
  // Other participants' statuses of this UAV id, until the first step (AgentSession::onClaim),
  // and with direct plans the other UAVs' (AgentSession::onPeerStatus).
  void takeClaims();
  // The held state of this agent's UAV (a restart mid-run: AgentSession::onResume).
  void takeHeldState(Now now);
  // A neighbour's plan, from skein_plan (direct) or from a tick (relayed); both stamps are this
  // host's system clock (0: unknown).
  void handlePlan(const msg::UavPlan& m, std::int64_t source_ns, std::int64_t reception_ns,
                  const SenderKey& from = {}, Now now = {});
  bool relayed() const { return mission_.run.plan_exchange == dds::PlanExchange::kRelayed; }
  Matching matching() const;
  // One control period, with the lockstep bookkeeping.
  void runStep(std::int64_t k);
  void step(std::int64_t k, const StepInputs& in);
  // In a reader listener with the work lock (Wakeup): steps when the step is ready, so the
  // lockstep hot path has no hop to the main thread. True when the main thread must look.
  bool inlineWork();
  void logReady(Clock::time_point t_ready);
  void logClock();
  int end(const Decision& d);
  int finish();
  void publishDueStatus();
  void logNotices();
  dds::AgentCounters counters() const;

  Options opt_;
  dds::Wakeup& wakeup_;
  dds::SignalWatcher& signals_;
  std::uint64_t wake_seen_ = 0;
  std::string host_;
  AgentSession session_;

  // Listeners outlive the participant (declared before it).
  dds::Inbox<msg::Mission> mission_in_;
  dds::Inbox<msg::ObstacleMap> obstacles_in_;
  dds::Inbox<msg::StepTick> tick_in_;
  dds::Inbox<msg::ReferenceWindow> reference_in_;
  dds::Inbox<msg::UavPlan> plan_in_;
  dds::Inbox<msg::AgentStatus> claims_in_;       // who else claims this UAV id (claimTopic)
  dds::Inbox<msg::AgentStatus> peer_status_in_;  // the other UAVs' statuses (direct plans only)
  dds::Inbox<msg::UavTelemetry> held_state_in_;  // the ground station's last state of a lost UAV
  dds::WriterListener plan_listener_;
  dds::WriterListener telemetry_listener_;
  std::unique_ptr<dds::Participant> dds_;
  dds::fdds::Topic* plan_topic_ = nullptr;
  dds::fdds::Topic* telemetry_topic_ = nullptr;
  dds::fdds::Topic* obstacles_topic_ = nullptr;
  dds::fdds::Topic* tick_topic_ = nullptr;
  dds::fdds::Topic* reference_topic_ = nullptr;
  dds::fdds::Topic* status_topic_ = nullptr;
  dds::fdds::DataWriter* status_writer_ = nullptr;
  dds::fdds::DataWriter* claim_writer_ = nullptr;
  dds::fdds::DataReader* claim_reader_ = nullptr;
  dds::fdds::DataReader* peer_status_reader_ = nullptr;
  dds::fdds::DataWriter* plan_writer_ = nullptr;
  dds::fdds::DataWriter* telemetry_writer_ = nullptr;
  dds::fdds::DataReader* mission_reader_ = nullptr;
  dds::fdds::DataReader* obstacles_reader_ = nullptr;
  dds::fdds::DataReader* tick_reader_ = nullptr;
  dds::fdds::DataReader* reference_reader_ = nullptr;
  dds::fdds::DataReader* plan_reader_ = nullptr;
  dds::fdds::DataReader* held_state_reader_ = nullptr;

  dds::MissionInfo mission_;
  const UavSpec* me_ = nullptr;
  std::unique_ptr<UavAgentCore> core_;
  StepRecord held_state_;  // valid once the session was told of it
  NeighbourPlan held_plan_;  // the plan made with it
  std::unique_ptr<ReferenceTrajectory> reference_;
  std::vector<ReferencePoint> window_;

  struct TickArrival {
    std::int64_t source_ns, reception_ns, queued_ns, picked_ns;
  };
  std::map<std::int64_t, TickArrival> tick_arrivals_;
  StepTimes times_;
  dds::LatencyHistogram delivery_{msg::DELIVERY_BUCKETS};  // neighbours' plans: reception - source
  bool lockstep_running_ = false;  // listeners may step (inlineWork)
  std::int64_t inline_steps_ = 0;
};

}  // namespace skein::agent
