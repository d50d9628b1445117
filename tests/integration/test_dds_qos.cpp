// The QoS files: every communication model of deploy/qos/ is the delay model docs/distributed.md's
// table documents, on top of the one set of endpoint profiles all models share (endpoints.xml), and a
// model file finds those profiles beside it or else in deploy/qos/.
//
// Fast DDS keeps loaded profiles in a process-wide manager that cannot unload them, and every
// model file defines the same profile name, so each load runs in a fresh child (EXPECT_EXIT).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "skein/dds/participant.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/topics.hpp"

using namespace skein;
using namespace skein::dds;
namespace fs = std::filesystem;
namespace xml = eprosima::fastrtps::xmlparser;
namespace rtps = eprosima::fastrtps;

namespace {

const fs::path kQosDir = fs::path(SKEIN_SOURCE_DIR) / "deploy" / "qos";

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The models of docs/distributed.md's table "| `deploy/qos/NAME.xml` | d | loss | use |", parsed from
// its words: d "0", "2 always" or "uniform 0..2[, seeded]"; loss "none" or "20 % of plans".
// The link column: "latency L ± J ms; bursts P % of B s; outages O s every E s; half lost at R m
// (width W m)", any of the parts.
void readLink(const std::string& link, const std::string& name, DelayModelParams& d) {
  const std::regex latency(R"(latency ([\d.]+) ± ([\d.]+) ms)"), bursts(R"(bursts ([\d.]+) % of ([\d.]+) s)");
  const std::regex outages(R"(outages ([\d.]+) s every ([\d.]+) s)");
  const std::regex range(R"(half lost at ([\d.]+) m \(width ([\d.]+) m\))");
  std::istringstream parts(link);
  std::smatch v;
  for (std::string part; std::getline(parts, part, ';');) {
    part = part.substr(part.find_first_not_of(' '));
    if (std::regex_match(part, v, latency)) {
      d.latency_ms = std::stod(v[1]);
      d.jitter_ms = std::stod(v[2]);
    } else if (std::regex_match(part, v, bursts)) {
      d.burst_loss = std::stod(v[1]) / 100.0;
      d.burst_s = std::stod(v[2]);
    } else if (std::regex_match(part, v, outages)) {
      d.outage_s = std::stod(v[1]);
      d.outage_every_s = std::stod(v[2]);
    } else if (std::regex_match(part, v, range)) {
      d.range_half_loss_m = std::stod(v[1]);
      d.range_width_m = std::stod(v[2]);
    } else {
      ADD_FAILURE() << "docs/distributed.md: cannot read the link part '" << part << "' of " << name;
    }
  }
}

std::map<std::string, DelayModelParams> documentedModels() {
  std::map<std::string, DelayModelParams> out;
  std::istringstream readme(readText(fs::path(SKEIN_SOURCE_DIR) / "docs" / "distributed.md"));
  const std::regex row(R"(^\| `deploy/qos/(\w+)\.xml` \| ([^|]+) \| ([^|]+) \| ([^|]+) \|)");
  const std::regex uniform(R"(uniform (\d+)\.\.(\d+).*)"), fixed(R"((\d+)( always)?)");
  const std::regex loss(R"((\d+) % of plans)");
  std::smatch m, v;
  for (std::string line; std::getline(readme, line);) {
    if (!std::regex_search(line, m, row)) continue;
    DelayModelParams d;
    const std::string delay = m[2].str().substr(0, m[2].str().find_last_not_of(' ') + 1);
    const std::string drop = m[3].str().substr(0, m[3].str().find_last_not_of(' ') + 1);
    if (std::regex_match(delay, v, uniform)) {
      d.min_steps = std::stoi(v[1]);
      d.max_steps = std::stoi(v[2]);
    } else if (std::regex_match(delay, v, fixed)) {
      d.min_steps = d.max_steps = std::stoi(v[1]);
    } else {
      ADD_FAILURE() << "docs/distributed.md: cannot read the delay '" << delay << "' of " << m[1];
    }
    if (std::regex_match(drop, v, loss))
      d.drop_probability = std::stoi(v[1]) / 100.0;
    else if (drop != "none")
      ADD_FAILURE() << "docs/distributed.md: cannot read the loss '" << drop << "' of " << m[1];
    const std::string link = m[4].str().substr(0, m[4].str().find_last_not_of(' ') + 1);
    if (link != "none") readLink(link, m[1], d);
    out[m[1]] = d;
  }
  return out;
}

// Differences between the loaded endpoint profiles and the QoS endpoints.xml documents
// (the ones the protocol relies on); empty when they match.
std::string endpointQosDifferences() {
  std::ostringstream bad;
  auto reader = [&](const char* name, rtps::DurabilityQosPolicyKind durability, int depth) {
    rtps::SubscriberAttributes a;
    if (xml::XMLProfileManager::fillSubscriberAttributes(name, a, false) != xml::XMLP_ret::XML_OK) {
      bad << name << " missing; ";
      return a;
    }
    if (a.qos.m_reliability.kind != rtps::RELIABLE_RELIABILITY_QOS) bad << name << " not RELIABLE; ";
    if (a.qos.m_durability.kind != durability) bad << name << " durability; ";
    if (a.topic.historyQos.kind != rtps::KEEP_LAST_HISTORY_QOS || a.topic.historyQos.depth != depth)
      bad << name << " history depth " << a.topic.historyQos.depth << " (expected KEEP_LAST " << depth
          << "); ";
    if (a.qos.data_sharing.kind() != eprosima::fastdds::dds::OFF) bad << name << " data sharing on; ";
    if (!a.properties.properties().empty()) bad << name << " has properties; ";
    if (a.historyMemoryPolicy != rtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE)
      bad << name << " history not DYNAMIC_REUSABLE; ";
    return a;
  };
  reader("plan_reader", rtps::VOLATILE_DURABILITY_QOS, 8);
  reader("telemetry_reader", rtps::TRANSIENT_LOCAL_DURABILITY_QOS, 32);  // --resume gets the history
  reader("mission_reader", rtps::TRANSIENT_LOCAL_DURABILITY_QOS, 1);
  reader("obstacles_reader", rtps::TRANSIENT_LOCAL_DURABILITY_QOS, 1);
  reader("reference_reader", rtps::VOLATILE_DURABILITY_QOS, 8);
  const auto status = reader("status_reader", rtps::TRANSIENT_LOCAL_DURABILITY_QOS, 1);
  const auto tick = reader("tick_reader", rtps::VOLATILE_DURABILITY_QOS, 8);
  for (const auto* a : {&status, &tick})
    if (a->qos.m_liveliness.kind != rtps::AUTOMATIC_LIVELINESS_QOS ||
        a->qos.m_liveliness.lease_duration.seconds != 2)
      bad << "status/tick reader liveliness not AUTOMATIC 2 s; ";
  // No pool reserved up front at the types' bounds (endpoints.xml "Memory": 9 MB per agent).
  for (const char* name : {"plan_writer", "telemetry_writer", "status_writer", "mission_writer", "obstacles_writer",
                           "reference_writer", "tick_writer"}) {
    rtps::PublisherAttributes w;
    if (xml::XMLProfileManager::fillPublisherAttributes(name, w, false) != xml::XMLP_ret::XML_OK)
      bad << name << " missing; ";
    else if (w.historyMemoryPolicy != rtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE)
      bad << name << " history not DYNAMIC_REUSABLE; ";
  }
  rtps::PublisherAttributes plan;
  xml::XMLProfileManager::fillPublisherAttributes("plan_writer", plan, false);
  if (plan.qos.m_lifespan.duration.seconds != 3) bad << "plan_writer lifespan not 3 s; ";
  if (plan.times.heartbeatPeriod.seconds != 1) bad << "plan_writer heartbeat not 1 s; ";
  return bad.str();
}

// Reads `qos_file` as the programs do and exits: 0, or 2 after printing the refusal (EXPECT_EXIT).
[[noreturn]] void loadOrExit(const std::string& qos_file) {
  try {
    delayModelFromQosFile(qos_file);
  } catch (const DdsError& e) {
    std::cerr << e.what() << std::endl;
    std::exit(2);
  }
  std::exit(0);
}

class QosFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/skein_qos_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `text` as dir_/sub/name; returns the path.
  fs::path write(const std::string& sub, const std::string& name, const std::string& text) {
    fs::create_directories(dir_ / sub);
    std::ofstream(dir_ / sub / name) << text;
    return dir_ / sub / name;
  }

  fs::path dir_;
};

TEST_F(QosFiles, EveryModelIsTheReadmesOnTheSharedEndpointQos) {
  const auto documented = documentedModels();
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(kQosDir))
    if (e.path().extension() == ".xml" && e.path().filename() != "endpoints.xml")
      files.insert(e.path().stem().string());
  std::set<std::string> names;
  for (const auto& [name, model] : documented) names.insert(name);
  EXPECT_EQ(files, names) << "every model file of deploy/qos/ is a row of docs/distributed.md's table";
  ASSERT_EQ(documented.size(), 7u);
  for (const auto& [name, expected] : documented) {
    const std::string path = (kQosDir / (name + ".xml")).string();
    SCOPED_TRACE(path);
    EXPECT_EQ(fs::weakly_canonical(endpointsFileFor(path)), fs::weakly_canonical(kQosDir / "endpoints.xml"));
    EXPECT_EXIT(
        {
          const DelayModelParams d = delayModelFromQosFile(path);
          std::string bad = endpointQosDifferences();
          DelayModelParams same_seed = expected;
          same_seed.seed = d.seed;
          if (!(d == same_seed))
            bad += "delay model " + describeDelayModel(d) + ", docs/distributed.md says " +
                   describeDelayModel(same_seed);
          std::cerr << bad << std::endl;
          std::exit(bad.empty() ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "");
  }
}

TEST_F(QosFiles, AModelUsesTheEndpointsBesideItElseThoseOfDeploy) {
  const std::string model = readText(kQosDir / "paper_delay.xml");
  const auto alone = write("alone", "paper_delay.xml", model);
  EXPECT_EQ(fs::weakly_canonical(endpointsFileFor(alone.string())),
            fs::weakly_canonical(kQosDir / "endpoints.xml"));

  // A folder with its own endpoints.xml, whose plan reader keeps 5 plans (>= d_max + 2 = 4).
  std::string endpoints = readText(kQosDir / "endpoints.xml");
  const std::string depth8 = "<depth>8</depth>";
  const auto plan = endpoints.find(depth8, endpoints.find("profile_name=\"plan_reader\""));
  ASSERT_NE(plan, std::string::npos);
  endpoints.replace(plan, depth8.size(), "<depth>5</depth>");
  write("own", "endpoints.xml", endpoints);
  const auto own = write("own", "paper_delay.xml", model);
  EXPECT_EQ(endpointsFileFor(own.string()), (dir_ / "own" / "endpoints.xml").string());
  EXPECT_EXIT(
      {
        const DelayModelParams d = delayModelFromQosFile(own.string());
        rtps::SubscriberAttributes a;
        xml::XMLProfileManager::fillSubscriberAttributes("plan_reader", a, false);
        std::exit(d.max_steps == 2 && a.topic.historyQos.depth == 5 ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");

  // Depth 3 cannot hold d_max + 2 = 4 plans: refused, naming both files.
  endpoints.replace(plan, depth8.size(), "<depth>3</depth>");
  write("shallow", "endpoints.xml", endpoints);
  const auto shallow = write("shallow", "paper_delay.xml", model);
  EXPECT_EXIT(loadOrExit(shallow.string()), ::testing::ExitedWithCode(2),
              "shallow/endpoints.xml: plan_reader: history depth 3 is below max_steps \\+ 2 = 4 "
              "of --qos .*shallow/paper_delay.xml");
}

TEST_F(QosFiles, AFileOfTheSharedProfilesIsRefusedAsAModelNamingTheSharedFile) {
  // A file that redefines the shared profiles instead of holding a model.
  const auto whole = write("whole", "model.xml", readText(kQosDir / "endpoints.xml"));
  EXPECT_EXIT(loadOrExit(whole.string()), ::testing::ExitedWithCode(2),
              "model.xml: Fast DDS rejected.*endpoint profiles are in .*deploy/qos/endpoints.xml");
}

}  // namespace

// Realtime: the telemetry history holds one heartbeat timeout of steps and 8 more, so the rows of
// a link outage the ground station rides out (the UAV not lost) all come back; lockstep keeps the
// profile's depth (a step waits for every row anyway).
TEST(TelemetryHistory, RealtimeDepthCoversTheHeartbeatTimeout) {
  EXPECT_EQ(telemetryHistoryDepth(32, false, 3, 10, 0.5), 32);
  EXPECT_EQ(telemetryHistoryDepth(32, true, 3, 10, 0.5), 68);   // 60 steps in 3 s at x10
  EXPECT_EQ(telemetryHistoryDepth(32, true, 3, 1, 0.5), 32);    // 6 steps: the profile's is more
  EXPECT_EQ(telemetryHistoryDepth(32, true, 3, 8, 0.5), 56);
  EXPECT_EQ(telemetryHistoryDepth(32, true, 3.01, 10, 0.5), 69);  // a part step counts whole
  EXPECT_EQ(telemetryHistoryDepth(32, true, 1e9, 10, 0.5), 4096);
  EXPECT_EQ(telemetryHistoryDepth(32, true, 3, 0, 0.5), 32);    // nonsense: the profile's
  fdds::DataWriterQos q;
  q.resource_limits().max_instances = 136;
  setHistoryDepth(q, 68);
  EXPECT_EQ(q.history().depth, 68);
  EXPECT_EQ(q.resource_limits().max_samples_per_instance, 68);
  EXPECT_EQ(q.resource_limits().max_samples, 68 * 136);
}
