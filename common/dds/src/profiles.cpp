#include "skein/dds/profiles.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "skein/dds/paths.hpp"
#include "skein/dds/topics.hpp"
#include "skein/scenario/scenario_ranges.hpp"

namespace skein::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
namespace xml = eprosima::fastrtps::xmlparser;

namespace {

std::mutex g_loaded_mutex;
std::set<std::string> g_loaded;  // canonical paths already given to Fast DDS

std::string canonical(const std::string& path) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(path, ec);
  return ec ? path : p.string();
}

const char* const kSkeinProfiles[] = {kMissionProfile, kReferenceProfile, kObstaclesProfile,
                                      kTickProfile,    kPlanProfile,      kTelemetryProfile,
                                      kStatusProfile};

// A KEEP_LAST history keeps `depth` samples per instance: below 1 it keeps none (Fast DDS 2.9
// accepts <depth>-5</depth> and then delivers nothing the protocol waits for).
void checkHistory(const std::string& file, const std::string& profile,
                  const eprosima::fastrtps::HistoryQosPolicy& history) {
  if (history.kind == eprosima::fastrtps::KEEP_LAST_HISTORY_QOS && history.depth < 1)
    throw DdsError(file + ": " + profile + ": history depth " + std::to_string(history.depth) +
                   ": expected an integer >= 1 (KEEP_LAST keeps that many samples per instance)");
}

}  // namespace

void loadProfileFile(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw DdsError(option + " " + path + ": no such file");
  const std::string key = canonical(path);
  std::lock_guard<std::mutex> lock(g_loaded_mutex);
  if (g_loaded.count(key)) return;
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK)
    throw DdsError(option + " " + path +
                   ": Fast DDS rejected the XML profile file (see its messages above)");
  g_loaded.insert(key);
}

void forgetProfileFiles() {
  std::lock_guard<std::mutex> lock(g_loaded_mutex);
  g_loaded.clear();
  xml::XMLProfileManager::DeleteInstance();
}

std::string endpointsFileFor(const std::string& qos_file) {
  const auto beside = std::filesystem::path(qos_file).parent_path() / kEndpointsFile;
  std::error_code ec;
  if (std::filesystem::is_regular_file(beside, ec)) return beside.string();
  return findDeployFile(std::string("qos/") + kEndpointsFile);
}

void loadQosFiles(const std::string& qos_file) {
  const std::string endpoints = endpointsFileFor(qos_file);
  loadProfileFile(endpoints, "endpoint QoS");
  try {
    loadProfileFile(qos_file, "--qos");
  } catch (const DdsError& e) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(qos_file, ec)) throw;
    // The likeliest cause: a complete profile file, which redefines the shared profiles.
    throw DdsError(std::string(e.what()) + "; a qos FILE holds only the " + kDelayModelProfile +
                   " profile, the endpoint profiles are in " + endpoints);
  }
}

void loadEndpointsOnly() {
  const std::string endpoints = findDeployFile(std::string("qos/") + kEndpointsFile);
  loadProfileFile(endpoints, "endpoint QoS");
  checkEndpointProfiles(endpoints);
}

void checkEndpointProfiles(const std::string& endpoints) {
  for (const char* p : kSkeinProfiles) {
    eprosima::fastrtps::PublisherAttributes pub;
    eprosima::fastrtps::SubscriberAttributes sub;
    const std::string w = std::string(p) + "_writer", r = std::string(p) + "_reader";
    if (xml::XMLProfileManager::fillPublisherAttributes(w, pub, false) != xml::XMLP_ret::XML_OK)
      throw DdsError(endpoints + ": no data_writer profile '" + w + "'");
    if (xml::XMLProfileManager::fillSubscriberAttributes(r, sub, false) != xml::XMLP_ret::XML_OK)
      throw DdsError(endpoints + ": no data_reader profile '" + r + "'");
    checkHistory(endpoints, w, pub.topic.historyQos);
    checkHistory(endpoints, r, sub.topic.historyQos);
  }
}

void checkQosProfiles(const std::string& qos_file) {
  loadQosFiles(qos_file);
  checkEndpointProfiles(endpointsFileFor(qos_file));
  eprosima::fastrtps::SubscriberAttributes model;
  if (xml::XMLProfileManager::fillSubscriberAttributes(kDelayModelProfile, model, false) !=
      xml::XMLP_ret::XML_OK)
    throw DdsError("--qos " + qos_file + ": no data_reader profile '" + kDelayModelProfile +
                   "' (the communication model)");
}

namespace {

template <typename T>
bool parseNumber(const std::string& text, T& out) {
  const char* b = text.data();
  const char* e = b + text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(*b))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(e[-1]))) --e;
  if (b == e) return false;
  if constexpr (std::is_floating_point_v<T>) {
    // std::from_chars for double is not in every libstdc++; strtod on a copy is exact too.
    const std::string s(b, e);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (errno != 0 || end != s.c_str() + s.size()) return false;
    out = static_cast<T>(v);
    return true;
  } else {
    const auto res = std::from_chars(b, e, out);
    return res.ec == std::errc() && res.ptr == e;
  }
}

}  // namespace

namespace {

// Fast DDS keeps every <property> of a profile, and its look-up finds the first: a skein.*
// property given twice would silently take the first value.
void refuseDuplicates(const eprosima::fastrtps::rtps::PropertyPolicy& props,
                      const std::string& source) {
  std::map<std::string, std::string> seen;
  for (const auto& p : props.properties()) {
    if (p.name().rfind("skein.", 0) != 0) continue;
    const auto [it, fresh] = seen.emplace(p.name(), p.value());
    if (!fresh)
      throw DdsError(source + ": " + kDelayModelProfile + " property '" + p.name() +
                     "' is given twice, with values '" + it->second + "' and '" + p.value() +
                     "': expected it once");
  }
}

}  // namespace

DelayModelParams delayModelFromProperties(const eprosima::fastrtps::rtps::PropertyPolicy& props,
                                          const std::string& source) {
  using eprosima::fastrtps::rtps::PropertyPolicyHelper;
  refuseDuplicates(props, source);
  auto where = [&](const char* key) {
    return source + ": " + kDelayModelProfile + " property '" + key + "'";
  };
  auto text = [&](const char* key, bool required) -> const std::string* {
    const std::string* v = PropertyPolicyHelper::find_property(props, key);
    if (!v && required) throw DdsError(where(key) + " is missing");
    return v;
  };
  // The scenario's delay keys and these properties share one table of ranges.
  const Range& min_range = scenarioRange("delay.min_steps");
  Range max_range = scenarioRange("delay.max_steps");
  const Range& drop_range = scenarioRange("delay.drop_probability");
  DelayModelParams d;
  const std::string* min_s = text(kDelayMinProperty, true);
  const std::string* max_s = text(kDelayMaxProperty, true);
  if (!parseNumber(*min_s, d.min_steps) || !min_range.contains(d.min_steps))
    throw DdsError(where(kDelayMinProperty) + ": value '" + *min_s + "': " +
                   min_range.describe("an integer"));
  max_range.lo = d.min_steps;
  max_range.lo_name = "min_steps";
  if (!parseNumber(*max_s, d.max_steps) || !max_range.contains(d.max_steps))
    throw DdsError(where(kDelayMaxProperty) + ": value '" + *max_s + "': " +
                   max_range.describe("an integer"));
  if (const std::string* drop = text(kDropProperty, false)) {
    if (!parseNumber(*drop, d.drop_probability) || !std::isfinite(d.drop_probability) ||
        !drop_range.contains(d.drop_probability))
      throw DdsError(where(kDropProperty) + ": value '" + *drop + "': " +
                     drop_range.describe("a number"));
  }
  for (const LinkKey& k : kLinkKeys) {
    const std::string name = std::string("skein.delay.") + k.key;
    const std::string* v = text(name.c_str(), false);
    if (!v) continue;
    double& field = d.*k.field;
    Range r = scenarioRange((std::string("delay.") + k.key).c_str());
    if (!parseNumber(*v, field) || !std::isfinite(field) || !r.contains(field))
      throw DdsError(where(name.c_str()) + ": value '" + *v + "': " + r.describe("a number"));
  }
  if (const std::string bad = delayModelProblem(d, 0); !bad.empty())
    throw DdsError(source + ": " + kDelayModelProfile + ": " + bad);
  if (const std::string* seed = text(kSeedProperty, false)) {
    if (!parseNumber(*seed, d.seed))
      throw DdsError(where(kSeedProperty) + ": value '" + *seed +
                     "': expected an unsigned 64-bit integer");
  }
  return d;
}

DelayModelParams delayModelFromQosFile(const std::string& qos_file) {
  checkQosProfiles(qos_file);
  eprosima::fastrtps::SubscriberAttributes model, plan;
  xml::XMLProfileManager::fillSubscriberAttributes(kDelayModelProfile, model, false);
  const DelayModelParams d = delayModelFromProperties(model.properties, qos_file);
  // The plan reader must keep every plan the model may still use: the shared profile is checked
  // against this model.
  const std::string endpoints = endpointsFileFor(qos_file);
  xml::XMLProfileManager::fillSubscriberAttributes(std::string(kPlanProfile) + "_reader", plan, false);
  if (plan.qos.m_reliability.kind != eprosima::fastrtps::RELIABLE_RELIABILITY_QOS)
    throw DdsError(endpoints + ": plan_reader: reliability must be RELIABLE");
  if (plan.topic.historyQos.kind == eprosima::fastrtps::KEEP_LAST_HISTORY_QOS &&
      plan.topic.historyQos.depth < d.max_steps + 2)
    throw DdsError(endpoints + ": plan_reader: history depth " +
                   std::to_string(plan.topic.historyQos.depth) + " is below max_steps + 2 = " +
                   std::to_string(d.max_steps + 2) + " of --qos " + qos_file);
  return d;
}

std::string profileName(const std::string& qos_file) {
  return std::filesystem::path(qos_file).stem().string();
}

}  // namespace skein::dds
