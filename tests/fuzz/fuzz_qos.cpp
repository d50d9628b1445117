// libFuzzer target: the QoS profile reader (a --qos communication model file, XML text, read
// beside the shared deploy/qos/endpoints.xml). Every input must be refused with a DdsError or
// give a delay model inside its documented bounds.
#include <cstdint>
#include <filesystem>

#include <fastdds/dds/log/Log.hpp>

#include "fuzz_support.hpp"
#include "skein/dds/profiles.hpp"

namespace {

std::filesystem::path g_model;  // the input, written beside a copy of endpoints.xml

}  // namespace

// Fast DDS's parser allocates large attribute objects for every profile: with ASan's default
// 256 MB quarantine of freed memory most of a run is page faults.
extern "C" const char* __asan_default_options() { return "quarantine_size_mb=16"; }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  eprosima::fastdds::dds::Log::ClearConsumers();  // Fast DDS's parser errors: expected, not news
  const auto dir = skein::fuzz::scratchDir("qos");
  std::filesystem::copy_file(skein::fuzz::sourceDir() / "deploy" / "qos" / "endpoints.xml", dir / "endpoints.xml",
                             std::filesystem::copy_options::overwrite_existing);
  g_model = dir / "model.xml";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  skein::fuzz::writeFile(g_model, data, size);
  skein::dds::forgetProfileFiles();
  skein::DelayModelParams d;
  try {
    d = skein::dds::delayModelFromQosFile(g_model.string());
  } catch (const skein::dds::DdsError&) {
    return 0;  // refused, naming the file
  }
  SKEIN_FUZZ_REQUIRE(d.min_steps >= 0 && d.min_steps <= d.max_steps && d.max_steps <= skein::kMaxDelaySteps,
                     "0 <= min_steps <= max_steps <= 20");
  SKEIN_FUZZ_REQUIRE(std::isfinite(d.drop_probability) && d.drop_probability >= 0 && d.drop_probability <= 1,
                     "drop_probability in [0, 1]");
  return 0;
}
