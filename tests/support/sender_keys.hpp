#pragma once
// Participants for the identity tests: key(n) is participant n (keys order as n does).
#include <cstdint>

#include "skein/protocol/sender_key.hpp"

namespace skein::test {

inline SenderKey key(std::uint8_t n) {
  SenderKey k;
  k.bytes[0] = 1;
  k.bytes[11] = n;
  return k;
}

}  // namespace skein::test
