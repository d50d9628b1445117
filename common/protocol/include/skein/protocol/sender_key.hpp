#pragma once
// Who sent a sample, as the protocol cores (AgentSession, RunMonitor) see it: the sending DDS
// participant's GUID prefix, 12 opaque bytes. The adapters copy it from the sample's writer
// handle; the cores only compare keys (cheap: no strings on the hot path) and print one when they
// name a participant. All zero: unknown (a sample whose sender is not told, e.g. a relayed plan).
#include <array>
#include <cctype>
#include <optional>
#include <cstdint>
#include <cstdio>
#include <string>

namespace skein {

struct SenderKey {
  std::array<std::uint8_t, 12> bytes{};

  bool known() const {
    for (std::uint8_t b : bytes)
      if (b != 0) return true;
    return false;
  }
  bool operator==(const SenderKey& o) const { return bytes == o.bytes; }
  bool operator!=(const SenderKey& o) const { return bytes != o.bytes; }
  bool operator<(const SenderKey& o) const { return bytes < o.bytes; }
  // As Fast DDS prints a GUID prefix: "01.0f.a3.…" (12 bytes).
  std::string text() const {
    std::string out;
    char hex[4];
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      std::snprintf(hex, sizeof hex, "%02x", bytes[i]);
      out += (i ? "." : "") + std::string(hex);
    }
    return out;
  }
  // The inverse of text(); nullopt unless it is 12 two-digit hex bytes separated by dots.
  static std::optional<SenderKey> parse(const std::string& s) {
    SenderKey k;
    if (s.size() != 12 * 3 - 1) return std::nullopt;
    for (std::size_t i = 0; i < k.bytes.size(); ++i) {
      if (i > 0 && s[i * 3 - 1] != '.') return std::nullopt;
      unsigned v = 0;
      for (char c : s.substr(i * 3, 2)) {
        const int d = std::isdigit(static_cast<unsigned char>(c)) ? c - '0'
                      : (c >= 'a' && c <= 'f')                   ? c - 'a' + 10
                      : (c >= 'A' && c <= 'F')                   ? c - 'A' + 10
                                                                 : -1;
        if (d < 0) return std::nullopt;
        v = v * 16 + static_cast<unsigned>(d);
      }
      k.bytes[i] = static_cast<std::uint8_t>(v);
    }
    return k;
  }
};

}  // namespace skein
