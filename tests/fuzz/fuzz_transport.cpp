// libFuzzer target: the transport profile reader (a --dds participant profile file, XML text).
// Every input must be refused with a DdsError or give a participant QoS that cannot fall back
// on Fast DDS's built-in transports. Nothing is opened: the QoS is read, not used.
#include <cstdint>
#include <filesystem>

#include <fastdds/dds/log/Log.hpp>

#include "fuzz_support.hpp"
#include "skein/dds/participant.hpp"
#include "skein/dds/profiles.hpp"

namespace {

std::filesystem::path g_file;

}  // namespace

// Fast DDS's parser allocates large attribute objects for every profile: with ASan's default
// 256 MB quarantine of freed memory most of a run is page faults.
extern "C" const char* __asan_default_options() { return "quarantine_size_mb=16"; }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  eprosima::fastdds::dds::Log::ClearConsumers();
  g_file = skein::fuzz::scratchDir("transport") / "dds.xml";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  skein::fuzz::writeFile(g_file, data, size);
  skein::dds::forgetProfileFiles();
  eprosima::fastdds::dds::DomainParticipantQos qos;
  try {
    skein::dds::loadProfileFile(g_file.string(), "--dds");
    qos = skein::dds::participantQosFromProfile(g_file.string());
  } catch (const skein::dds::DdsError&) {
    return 0;
  }
  SKEIN_FUZZ_REQUIRE(!qos.transport().use_builtin_transports, "no built-in transports");
  SKEIN_FUZZ_REQUIRE(!qos.transport().user_transports.empty(), "user transports listed");
  return 0;
}
