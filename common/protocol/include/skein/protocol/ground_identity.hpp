#pragma once
// The ground station's half of the identity rules (docs/security.md, run integrity): which
// participant flies each UAV id of the run, the participants refused for an id, the writers
// rejected for what they claim, and the other ground stations heard for the run. RunMonitor owns
// one; the rules are those of the agents (agent_identity.hpp), so that both sides agree.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "skein/protocol/notice.hpp"
#include "skein/protocol/rejected_writers.hpp"
#include "skein/protocol/sender_key.hpp"

namespace skein {

// A participant refused because another one already flies the UAV id it claims.
struct RefusedClaim {
  int id = 0;
  SenderKey who;
  int pid = 0;  // from its status (0: only its telemetry was seen)
  std::string host;
  SenderKey holder;  // the one flying the id when it was refused
  std::uint64_t samples = 0;  // its statuses and telemetry dropped
};

// Who a participant is, as its status says (pid 0: not told).
struct Speaker {
  int pid = 0;
  std::string host;
};

class GroundOrigins {
 public:
  // The first participant of the run to speak for UAV `id` holds it; before the first step a
  // lower key takes it over (holder: who the current holder is). False when `from` is refused:
  // counted, named once, its samples to be dropped.
  bool claim(int id, const SenderKey& from, const Speaker& speaker, const Speaker& holder, bool before_first_step,
             Notices& log);
  bool held(int id) const { return holders_.count(id) > 0; }
  // The holder of `id` (all zero when none).
  SenderKey holder(int id) const;
  // `from` may speak for `id` without a claim (no holder, or it is the holder).
  bool speaksFor(int id, const SenderKey& from) const { return !held(id) || holder(id) == from; }
  // The holder is gone: the next participant to claim the id binds it (a restarted agent).
  void release(int id) { holders_.erase(id); }
  const std::vector<RefusedClaim>& refused() const { return refused_; }

  void reject(const SenderKey& from, const std::string& topic, const std::string& reason, Notices& log) {
    rejected_.reject(from, topic, reason, log);
  }
  const RejectedWriters& rejected() const { return rejected_; }
  // Another ground station's mission for the run: true the first time `who` is heard.
  bool newOtherGround(const SenderKey& who);

 private:
  RefusedClaim& refusal(int id, const SenderKey& from);

  std::map<int, SenderKey> holders_;
  std::vector<RefusedClaim> refused_;
  RejectedWriters rejected_;
  std::vector<SenderKey> other_grounds_;
};

}  // namespace skein
