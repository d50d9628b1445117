#pragma once
// The agent's half of the identity rules (docs/security.md, run integrity; docs/design.md):
// which participant speaks for the run's control plane, who flies this agent's own UAV id
// (claims), and whose plans count for every other id (statuses and plans bind an id; contenders
// and deferred plans). AgentSession owns one and asks it; it keeps no clock: the session passes
// in what it knows of time (the ground station's silence, the step ticked, the stale limit).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <iterator>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "skein/protocol/agent_state.hpp"
#include "skein/protocol/notice.hpp"
#include "skein/protocol/rejected_writers.hpp"
#include "skein/protocol/sender_key.hpp"

namespace skein {

// A participant's AgentStatus for a UAV id: for the agent's own id, someone else claims it.
struct Claim {
  SenderKey from;
  std::uint64_t run_id = 0;
  AgentState state = AgentState::kWaitingMission;
  std::int64_t step = -1;  // its last step flown
  int pid = 0;
  std::string host;
};

// Who speaks for the run's control plane (mission, obstacle map, reference, ticks, held state)
// and who claims this agent's own id. Not a template: agent_identity.cpp.
class AgentOrigins {
 public:
  void setSelf(const SenderKey& self) { self_ = self; }
  const SenderKey& self() const { return self_; }
  // --ground: the only participant whose mission is taken.
  void expectGround(const SenderKey& ground) { expected_ground_ = ground; }
  // The first mission: false (rejected) when --ground names another participant.
  bool missionFrom(const SenderKey& from, Notices& log);
  // The run's ground station from now on: the mission's writer (unknown: nothing is checked).
  void bindGround(const SenderKey& from) { ground_ = from; }
  const SenderKey& ground() const { return ground_; }
  // A control-plane sample: true when it may be taken. silent_s: how long the bound ground
  // station has been silent mid-run, if long enough that the next one to speak takes the run
  // over (a ground station restarted with --resume).
  bool fromGround(const SenderKey& from, const std::string& topic, std::optional<double> silent_s, Notices& log);

  // Statuses of this agent's own id from other participants.
  void onClaim(const Claim& c);
  void onClaimGone(const SenderKey& from) { claims_.erase(from); }
  // Before its first step: the live claimant in run `run_id` that keeps the id (it has flown a
  // step, or has the lower key); null when none.
  const Claim* idTakenBy(std::uint64_t run_id) const;

  void reject(const SenderKey& from, const std::string& topic, const std::string& reason, Notices& log) {
    rejected_.reject(from, topic, reason, log);
  }
  const RejectedWriters& rejected() const { return rejected_; }

 private:
  SenderKey self_;
  std::optional<SenderKey> expected_ground_;
  SenderKey ground_;
  std::map<SenderKey, Claim> claims_;
  RejectedWriters rejected_;
};

// Texts of the plan rules' notices (agent_identity.cpp).
namespace identity_text {
std::string planSenderStale(int id, const SenderKey& from, const SenderKey& holder, std::int64_t newest);
std::string plansRefused(int id, const SenderKey& from, const SenderKey& holder);
std::string tooManyEarly(int id, std::int64_t step, std::size_t senders);
std::string earlyUnbound(int id, std::int64_t step);
std::string contenderTaken(int id, const SenderKey& from, std::size_t plans);
}  // namespace identity_text

enum class PlanAdmission { kAccepted, kRefused, kDeferred };

// Whose plans count for each other UAV id. Plan: the agent's plan type (its `step` is read).
// The first participant whose status (before step 0; the lower key wins a tie) or valid plan
// comes for an id holds it; another one's plans are refused (counted, the first named) and the
// newest kContenderPlans of the newest such contender kept, taken if the id is released. A
// holder silent for longer than a heartbeat timeout of mission time is replaced by the sender.
// Lockstep: a plan of a step not ticked yet, for an id nobody holds, is deferred until the
// step's tick: taken then if its sender's status has bound the id meanwhile, else rejected.
template <class Plan>
class PlanSenders {
 public:
  static constexpr std::size_t kContenderPlans = 8;         // the plan QoS's depth per UAV
  static constexpr std::size_t kDeferredSenders = 2 * 128;  // bounds the deferred plans against a flood

  bool bound(int id) const { return holders_.count(id) > 0; }
  // A status of UAV `id` in this run, before this agent's first step.
  void bindByStatus(int id, const SenderKey& from) {
    const auto [holder, first] = holders_.emplace(id, from);
    if (!first && claimTakesOver(holder->second, from, true)) holder->second = from;
  }
  // A valid plan of UAV `id` from a known participant. early: lockstep and its step not ticked
  // yet. stale_steps: a holder whose newest plan is more steps older than this is gone.
  PlanAdmission admit(int id, const Plan& plan, const SenderKey& from, bool early, double stale_steps,
                      AgentOrigins& origins, Notices& log) {
    if (early && !bound(id)) return defer(id, plan, from, origins, log);
    const auto [holder, first] = holders_.emplace(id, from);
    const auto newest = newest_.find(id);
    if (!first && holder->second != from && newest != newest_.end() &&
        static_cast<double>(plan.step - newest->second) > stale_steps) {
      log.info(identity_text::planSenderStale(id, from, holder->second, newest->second));
      holder->second = from;
    }
    if (!first && holder->second != from) {
      keepContender(id, plan, from);
      if (refused_++ == 0) log.warn(identity_text::plansRefused(id, from, holder->second));
      return PlanAdmission::kRefused;
    }
    std::int64_t& stamp = newest_.emplace(id, plan.step).first->second;
    stamp = std::max(stamp, plan.step);
    if (const auto c = contenders_.find(id); c != contenders_.end() && c->second.from == from) contenders_.erase(c);
    return PlanAdmission::kAccepted;
  }
  // The step `newest_tick` was ticked: the deferred plans of steps up to it, in the order they
  // came per participant, go to take(id, from, plan) if their sender holds the id by now (its
  // status and plan often come in one batch, the plan handled first); the others are rejected.
  template <class Take>
  void takeDue(std::int64_t newest_tick, AgentOrigins& origins, Notices& log, Take&& take) {
    std::vector<std::tuple<int, SenderKey, Plan>> due;
    for (auto it = deferred_.begin(); it != deferred_.end();) {
      std::vector<Plan>& early = it->second;
      for (auto p = early.begin(); p != early.end();) {
        if (p->step > newest_tick) {
          ++p;
          continue;
        }
        due.emplace_back(it->first.first, it->first.second, std::move(*p));
        p = early.erase(p);
      }
      it = early.empty() ? deferred_.erase(it) : std::next(it);
    }
    for (const auto& [id, from, plan] : due) {
      const auto holder = holders_.find(id);
      if (holder == holders_.end() || holder->second != from) {
        origins.reject(from, "plan of UAV " + std::to_string(id), identity_text::earlyUnbound(id, plan.step), log);
        continue;
      }
      take(id, from, plan);
    }
  }
  // UAV `id` is free again (why: for the log); the newest contender's refused plans go to
  // take(id, from, plan), the first of which binds it.
  template <class Take>
  void release(int id, const std::string& why, Notices& log, Take&& take) {
    holders_.erase(id);
    newest_.erase(id);
    log.info(why + ": the next participant to send its plans holds them");
    const auto c = contenders_.find(id);
    if (c == contenders_.end()) return;
    const Contender next = c->second;
    contenders_.erase(c);
    log.info(identity_text::contenderTaken(id, next.from, next.plans.size()));
    for (const Plan& p : next.plans) take(id, next.from, p);
  }
  // The ids whose plans come from `from`.
  std::vector<int> heldBy(const SenderKey& from) const {
    std::vector<int> ids;
    for (const auto& [id, holder] : holders_)
      if (holder == from) ids.push_back(id);
    return ids;
  }
  std::uint64_t refused() const { return refused_; }

 private:
  struct Contender {
    SenderKey from;
    std::vector<Plan> plans;  // its newest refused plans, oldest first
  };
  PlanAdmission defer(int id, const Plan& plan, const SenderKey& from, AgentOrigins& origins, Notices& log) {
    const auto key = std::make_pair(id, from);
    if (deferred_.count(key) == 0 && deferred_.size() >= kDeferredSenders) {
      origins.reject(from, "plan of UAV " + std::to_string(id), identity_text::tooManyEarly(id, plan.step, kDeferredSenders),
                     log);
      return PlanAdmission::kRefused;
    }
    std::vector<Plan>& early = deferred_[key];
    early.push_back(plan);
    if (early.size() > kContenderPlans) early.erase(early.begin());
    return PlanAdmission::kDeferred;
  }
  void keepContender(int id, const Plan& plan, const SenderKey& from) {
    Contender& c = contenders_[id];
    if (c.from != from) c = Contender{from, {}};
    c.plans.push_back(plan);
    if (c.plans.size() > kContenderPlans) c.plans.erase(c.plans.begin());
  }

  std::map<int, SenderKey> holders_;    // per UAV id: the participant whose plans count
  std::map<int, std::int64_t> newest_;  // per UAV id: the newest stamp of its holder's plans
  std::map<int, Contender> contenders_;  // per UAV id: the newest participant refused for it
  std::map<std::pair<int, SenderKey>, std::vector<Plan>> deferred_;  // per id and participant
  std::uint64_t refused_ = 0;
};

}  // namespace skein
