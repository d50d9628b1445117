// Received samples that the fuzzers (tests/fuzz) showed the programs taking badly, each as a
// regression: the sample is refused naming its bad field, or dropped, never used.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "skein/dds/type_support.hpp"
#include "skeinPubSubTypes.h"

using namespace skein;
using namespace skein::dds;

namespace {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

template <typename PubSub, typename T>
std::vector<std::uint8_t> bytesOf(T sample) {
  PubSub type;
  Payload payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return {payload.data, payload.data + payload.length};
}

// What the readers' type support makes of `bytes`: true and the sample, or false.
template <typename PubSub, typename T>
bool receive(const std::vector<std::uint8_t>& bytes, T& out) {
  Payload payload(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  CheckedTypeSupport<PubSub> type;
  return type.deserialize(&payload, &out);
}

}  // namespace

// skein_fuzz_samples: a boolean byte of 2 made the generated type support throw Fast CDR's
// BadParamException out of deserialize (so out of a reader's take(), ending the process). The
// registered type support refuses such bytes, and an unknown encapsulation, as it refuses a
// sample cut short; a valid sample still arrives whole.
TEST(DdsReceived, BytesThatAreNotASampleAreRefusedNotThrown) {
  msg::UavPlan plan;
  plan.id(3);
  plan.step(5);
  plan.positions().resize(6);
  plan.obstacle_active(false);
  const auto off = bytesOf<msg::UavPlanPubSubType>(plan);
  plan.obstacle_active(true);
  const auto on = bytesOf<msg::UavPlanPubSubType>(plan);
  ASSERT_EQ(off.size(), on.size());
  std::size_t flag = 0;  // the one byte the flag changes
  while (flag < on.size() && on[flag] == off[flag]) ++flag;
  ASSERT_LT(flag, on.size());
  msg::UavPlan got;
  ASSERT_TRUE((receive<msg::UavPlanPubSubType>(on, got)));
  EXPECT_TRUE(got.obstacle_active());
  EXPECT_EQ(got.positions().size(), 6u);

  auto not_a_bool = on;
  not_a_bool[flag] = 2;
  msg::UavPlanPubSubType generated;  // what was registered before
  Payload payload(static_cast<std::uint32_t>(not_a_bool.size()));
  std::copy(not_a_bool.begin(), not_a_bool.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(not_a_bool.size());
  EXPECT_ANY_THROW(generated.deserialize(&payload, &got));
  EXPECT_FALSE((receive<msg::UavPlanPubSubType>(not_a_bool, got)));

  auto unknown_encapsulation = on;
  unknown_encapsulation[1] = 0x7f;
  EXPECT_FALSE((receive<msg::UavPlanPubSubType>(unknown_encapsulation, got)));
  const std::vector<std::uint8_t> cut(on.begin(), on.begin() + 12);
  EXPECT_FALSE((receive<msg::UavPlanPubSubType>(cut, got)));
}
