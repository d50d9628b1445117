// libFuzzer target: the checks of every received message type (skein_dds convert*.cpp). A
// sample is built from the input as DDS builds it (the registered type support deserializes the
// CDR bytes) and checked as the agent or the ground station checks it; whatever is accepted must
// hold only finite values inside the checks' own ranges (what reaches the controller, the log
// and the summary).
#include <cstdint>
#include <cstring>

#include "samples.hpp"
#include "sample_properties.hpp"
#include "skein/dds/convert.hpp"
#include "skein/uav/held_plan.hpp"
#include "skein/dds/type_support.hpp"
#include "skeinPubSubTypes.h"

namespace {

using namespace skein;
using namespace skein::fuzz;
namespace msg = skein::msg;

const SampleContext* g_context = nullptr;

// heldState's raw output (the agent clamps speed and roll to the bounds after it): finite.
void requireFiniteState(const VehicleState& s) {
  requireFinite(s.x_m, "held state x_m");
  requireFinite(s.y_m, "held state y_m");
  requireFinite(s.heading_rad, "held state heading_rad");
  requireFinite(s.speed_mps, "held state speed_mps");
  requireFinite(s.roll_rad, "held state roll_rad");
}

// As the DataReader does with the type support the programs register: false when the bytes
// are not a sample of this type.
template <typename PubSubType, typename Message>
bool deserialize(const std::uint8_t* data, std::size_t size, Message& out) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  dds::CheckedTypeSupport<PubSubType> type;
  return type.deserialize(&payload, &out);
}

void fuzzMission(const std::uint8_t* d, std::size_t n) {
  msg::Mission m;
  dds::MissionInfo info;
  if (!deserialize<msg::MissionPubSubType>(d, n, m) || !dds::fromMission(m, info).empty()) return;
  requireMission(info);
}

void fuzzReference(const std::uint8_t* d, std::size_t n) {
  msg::ReferenceWindow m;
  std::vector<ReferencePoint> out;
  if (!deserialize<msg::ReferenceWindowPubSubType>(d, n, m) ||
      !dds::fromReferenceWindow(m, g_context->horizon, out).empty())
    return;
  requireWindow(out, g_context->horizon);
}

void fuzzObstacles(const std::uint8_t* d, std::size_t n) {
  msg::ObstacleMap m;
  std::vector<Obstacle> out;
  if (!deserialize<msg::ObstacleMapPubSubType>(d, n, m) || !dds::fromObstacleMap(m, out).empty()) return;
  requireObstacles(out);
}

void fuzzPlan(const std::uint8_t* d, std::size_t n) {
  msg::UavPlan m;
  NeighbourPlan plan;
  if (!deserialize<msg::UavPlanPubSubType>(d, n, m) || !dds::fromPlan(m, g_context->plan_length, plan).empty())
    return;
  requirePlan(plan, g_context->plan_length);
}

// As the agent takes a tick: its reference window and every relayed plan.
void fuzzTick(const std::uint8_t* d, std::size_t n) {
  msg::StepTick m;
  if (!deserialize<msg::StepTickPubSubType>(d, n, m)) return;
  msg::ReferenceWindow w;
  w.run_id(m.run_id());
  w.step(m.step());
  w.points(m.reference());
  std::vector<ReferencePoint> window;
  if (!m.reference().empty() && dds::fromReferenceWindow(w, g_context->horizon, window).empty())
    requireWindow(window, g_context->horizon);
  for (const msg::UavPlan& p : m.plans()) {
    NeighbourPlan plan;
    if (dds::fromPlan(p, g_context->plan_length, plan).empty()) requirePlan(plan, g_context->plan_length);
  }
}

// As the ground station takes telemetry: the record, then the plan it carries.
void fuzzTelemetry(const std::uint8_t* d, std::size_t n) {
  msg::UavTelemetry m;
  StepRecord r;
  dds::AgentCounters c;
  if (!deserialize<msg::UavTelemetryPubSubType>(d, n, m) || !dds::fromTelemetry(m, g_context->steps, r, c).empty())
    return;
  requireRecord(r, g_context->steps);
  msg::UavPlan relayed;
  if (!dds::planOfTelemetry(m, g_context->plan_length, 0, relayed).empty()) return;
  NeighbourPlan plan;
  SKEIN_FUZZ_REQUIRE(dds::fromPlan(relayed, g_context->plan_length, plan).empty(), "a relayed plan is a valid plan");
  requirePlan(plan, g_context->plan_length);
  // As a held state (skein_held_state, the same type): a restarted agent resumes on the plan's
  // continuation, which must stay finite however long the UAV was away.
  const ControllerParams& p = g_context->scenario.controller;
  for (std::int64_t k : {r.step + 1, r.step + 5, r.step + 4000})
    requireFiniteState(heldState(plan, k, g_context->scenario.dt_s, p.vehicle.gravity_mps2));
}

void fuzzStatus(const std::uint8_t* d, std::size_t n) {
  msg::AgentStatus m;
  if (!deserialize<msg::AgentStatusPubSubType>(d, n, m) || !dds::checkStatus(m).empty()) return;
  requireStatus(m);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_context = new SampleContext(paperContext());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto type = static_cast<SampleType>(data[0] % static_cast<int>(SampleType::kCount));
  const std::uint8_t* d = data + 1;
  const std::size_t n = size - 1;
  switch (type) {
    case SampleType::kMission: fuzzMission(d, n); break;
    case SampleType::kReference: fuzzReference(d, n); break;
    case SampleType::kObstacles: fuzzObstacles(d, n); break;
    case SampleType::kPlan: fuzzPlan(d, n); break;
    case SampleType::kTick: fuzzTick(d, n); break;
    case SampleType::kTelemetry: fuzzTelemetry(d, n); break;
    case SampleType::kStatus: fuzzStatus(d, n); break;
    case SampleType::kCount: break;
  }
  return 0;
}
