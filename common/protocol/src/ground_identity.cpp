// GroundOrigins (ground_identity.hpp): who flies which UAV id, as the ground station sees it.
#include "skein/protocol/ground_identity.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace skein {

SenderKey GroundOrigins::holder(int id) const {
  const auto it = holders_.find(id);
  return it == holders_.end() ? SenderKey{} : it->second;
}

RefusedClaim& GroundOrigins::refusal(int id, const SenderKey& from) {
  for (RefusedClaim& r : refused_)
    if (r.id == id && r.who == from) return r;
  refused_.push_back({id, from, 0, {}, holder(id), 0});
  return refused_.back();
}

bool GroundOrigins::claim(int id, const SenderKey& from, const Speaker& speaker, const Speaker& held_by,
                           bool before_first_step, Notices& log) {
  const auto it = holders_.find(id);
  if (it == holders_.end()) {  // a participant refused while the id was held, now its holder (a rejoin)
    refused_.erase(std::remove_if(refused_.begin(), refused_.end(),
                                  [&](const RefusedClaim& r) { return r.id == id && r.who == from; }),
                   refused_.end());
    holders_.emplace(id, from);
    return true;
  }
  SenderKey& current = it->second;
  if (current == from) return true;
  if (claimTakesOver(current, from, before_first_step)) {
    RefusedClaim& old = refusal(id, current);
    old.pid = held_by.pid;
    old.host = held_by.host;
    old.holder = from;
    log.warn(fmt::format("UAV {}: participant {} (pid {} on {}) and participant {} both claim it before step 0; "
                         "the lower key, {}, keeps it",
                         id, current.text(), held_by.pid, held_by.host, from.text(), from.text()));
    current = from;
    return true;
  }
  RefusedClaim& r = refusal(id, from);
  if (speaker.pid != 0) {
    r.pid = speaker.pid;
    r.host = speaker.host;
  }
  if (r.samples++ == 0)
    log.warn(fmt::format("refused participant {}{} claiming UAV {}: it is flown by participant {} (pid {} on {}); "
                         "its samples are dropped (counted, not logged)",
                         from.text(),
                         speaker.pid != 0 ? fmt::format(" (pid {} on {})", speaker.pid, speaker.host) : std::string(),
                         id, current.text(), held_by.pid, held_by.host));
  return false;
}

bool GroundOrigins::newOtherGround(const SenderKey& who) {
  if (std::find(other_grounds_.begin(), other_grounds_.end(), who) != other_grounds_.end()) return false;
  other_grounds_.push_back(who);
  return true;
}

}  // namespace skein
