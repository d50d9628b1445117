// Received samples that the fuzzers (tests/fuzz) showed the programs taking badly, each as a
// regression: the sample is refused naming its bad field, or dropped, never used.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "skein/dds/convert.hpp"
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

msg::AgentStatus runningStatus() {
  msg::AgentStatus s;
  s.id(2);
  s.run_id(7);
  s.state(msg::AGENT_RUNNING);
  s.step(3);
  s.pid(4242);
  s.host("skein-host");
  s.plan_writers_matched(4);
  s.plan_readers_matched(4);
  s.plan_delivery_histogram(std::vector<std::uint32_t>(msg::DELIVERY_BUCKETS, 0));
  s.plan_delivery_histogram()[80] = 3;
  s.plan_delivery_count(3);
  s.plan_delivery_max_us(1100.5);
  return s;
}

}  // namespace

// skein_fuzz_samples: an AgentStatus was taken unchecked, so an infinite largest latency reached
// the summary (as null) and a host name that is not UTF-8 made the run_status.json writer throw.
TEST(DdsReceived, AgentStatusIsCheckedNamingTheField) {
  EXPECT_EQ(checkStatus(runningStatus()), "");
  msg::AgentStatus waiting;  // before its first plan: no histogram, no latency
  waiting.id(1);
  waiting.step(-1);
  EXPECT_EQ(checkStatus(waiting), "");
  auto rejects = [](msg::AgentStatus s, const std::string& field) {
    const std::string why = checkStatus(s);
    EXPECT_NE(why.find("status of UAV " + std::to_string(s.id()) + ": " + field), std::string::npos) << why;
  };
  msg::AgentStatus s = runningStatus();
  s.plan_delivery_max_us(std::numeric_limits<double>::infinity());
  rejects(s, "plan_delivery_max_us: inf");
  s.plan_delivery_max_us(std::nan(""));
  rejects(s, "plan_delivery_max_us");
  s = runningStatus();
  s.host("skein-\xff\xfehost");
  rejects(s, "host");
  s = runningStatus();
  s.reason("cut in the middle of \xc3");
  rejects(s, "reason");
  s = runningStatus();
  s.plan_delivery_histogram().resize(3);
  rejects(s, "plan_delivery_histogram length: 3");
  s = runningStatus();
  s.plan_delivery_count(4);
  rejects(s, "plan_delivery_count: 4");
  s = runningStatus();
  s.state(static_cast<msg::AgentState>(9));
  rejects(s, "state: 9");
  s = runningStatus();
  s.step(-2);
  rejects(s, "step: -2");
  s = runningStatus();
  s.plan_writers_matched(-1);
  rejects(s, "plan_writers_matched: -1");
  s = runningStatus();
  s.reason("d\xc3\xa9j\xc3\xa0 vu, \xe2\x9c\x88 \xf0\x9f\x9b\xa9");  // accents, symbols, 4-byte code points
  EXPECT_EQ(checkStatus(s), "");
  s.reason("\xed\xa0\x80 surrogate");
  rejects(s, "reason");
  s.reason("\xc0\xaf overlong");
  rejects(s, "reason");
  // The writers it dropped samples of: their strings are checked like its own.
  s = runningStatus();
  msg::RejectedWriterReport w;
  w.participant("01.0f.5d.22.8a.41.00.00.01.00.00.00");
  w.topic("obstacle map");
  w.count(3);
  w.reason("the run's ground station is participant 01.0f.5d.22.8a.41.00.00.02.00.00.00");
  s.rejected_writers().push_back(w);
  EXPECT_EQ(checkStatus(s), "");
  s.rejected_writers()[0].reason("cut in the middle of \xc3");
  rejects(s, "rejected_writers reason");
}

// Bounded strings are cut at a character, so that an agent's own long reason passes its check.
TEST(DdsReceived, BoundedTextIsCutAtACharacter) {
  EXPECT_EQ(utf8Prefix("abc", 8), "abc");
  EXPECT_EQ(utf8Prefix("abcdef", 3), "abc");
  EXPECT_EQ(utf8Prefix("ab\xc3\xa9", 3), "ab");          // e-acute would be split
  EXPECT_EQ(utf8Prefix("a\xf0\x9f\x9b\xa9", 4), "a");  // so would a 4-byte code point
  EXPECT_EQ(utf8Prefix("a\xf0\x9f\x9b\xa9", 5), "a\xf0\x9f\x9b\xa9");
  std::string reason;
  while (reason.size() < 300) reason += "\xc3\xa9" "chec ";  // "echec" with an accent, many times
  msg::AgentStatus s = runningStatus();
  s.state(msg::AGENT_FAILED);
  s.reason(utf8Prefix(reason, 128).c_str());
  EXPECT_EQ(checkStatus(s), "");
  s.plan_writers_matched(80);  // other runs' writers on the same domain count too
  EXPECT_EQ(checkStatus(s), "");
}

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
