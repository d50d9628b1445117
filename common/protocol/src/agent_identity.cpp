// AgentOrigins (agent_identity.hpp): the control plane's participant and the claims of the
// agent's own id; and the texts of PlanSenders' notices.
#include "skein/protocol/agent_identity.hpp"

#include <fmt/format.h>

namespace skein {

bool AgentOrigins::missionFrom(const SenderKey& from, Notices& log) {
  if (!expected_ground_ || !from.known() || from == *expected_ground_) return true;
  reject(from, "mission", fmt::format("the ground station is participant {} (--ground)", expected_ground_->text()),
         log);
  return false;
}

bool AgentOrigins::fromGround(const SenderKey& from, const std::string& topic, std::optional<double> silent_s,
                              Notices& log) {
  if (!from.known() || !ground_.known() || from == ground_) return true;
  if (silent_s) {
    log.info(fmt::format("the run's control plane now comes from participant {} (participant {} was silent for "
                         "{:.1f} s)",
                         from.text(), ground_.text(), *silent_s));
    ground_ = from;
    return true;
  }
  reject(from, topic, fmt::format("the run's ground station is participant {}", ground_.text()), log);
  return false;
}

void AgentOrigins::onClaim(const Claim& c) {
  if (c.from == self_) return;
  if (c.state == AgentState::kFailed || c.state == AgentState::kDone || c.run_id == 0)
    claims_.erase(c.from);  // it flies nothing (any more)
  else
    claims_[c.from] = c;
}

const Claim* AgentOrigins::idTakenBy(std::uint64_t run_id) const {
  for (const auto& [key, c] : claims_)
    if (c.run_id == run_id && (c.step >= 0 || claimTakesOver(self_, key, true))) return &c;
  return nullptr;
}

namespace identity_text {

std::string planSenderStale(int id, const SenderKey& from, const SenderKey& holder, std::int64_t newest) {
  return fmt::format("UAV {}'s plans now come from participant {} (participant {} sent none since step {})", id,
                     from.text(), holder.text(), newest);
}

std::string plansRefused(int id, const SenderKey& from, const SenderKey& holder) {
  return fmt::format("refused plans of UAV {} from participant {}: UAV {}'s plans come from participant {} "
                     "(further ones are counted, not logged)",
                     id, from.text(), id, holder.text());
}

std::string tooManyEarly(int id, std::int64_t step, std::size_t senders) {
  return fmt::format("no status of UAV {} seen, step {} not ticked yet and {} early senders held already", id, step,
                     senders);
}

std::string earlyUnbound(int id, std::int64_t step) {
  return fmt::format("no status of UAV {} from this participant seen when step {} was ticked", id, step);
}

std::string contenderTaken(int id, const SenderKey& from, std::size_t plans) {
  return fmt::format("UAV {}'s plans now come from participant {} ({} of its plans refused before, taken now)", id,
                     from.text(), plans);
}

}  // namespace identity_text
}  // namespace skein
