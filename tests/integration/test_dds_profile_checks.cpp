// The profile files' checks that need no network: a skein.* property given twice, the delay
// model against the scenario's ranges, KEEP_LAST depths below 1, and participant profiles that
// could find no peer. Profiles load into Fast DDS's process-wide manager, so each file is read
// in a fresh child (EXPECT_EXIT).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "skein/dds/participant.hpp"
#include "skein/dds/profiles.hpp"

using namespace skein;
using namespace skein::dds;
namespace fs = std::filesystem;
using eprosima::fastrtps::rtps::PropertyPolicy;

namespace {

const fs::path kDeploy = fs::path(SKEIN_SOURCE_DIR) / "deploy";

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string refusal(const PropertyPolicy& p) {
  try {
    delayModelFromProperties(p, "f.xml");
  } catch (const DdsError& e) {
    return e.what();
  }
  return "";
}

PropertyPolicy model(const char* min_s, const char* max_s) {
  PropertyPolicy p;
  p.properties().emplace_back("skein.delay.min_steps", min_s);
  p.properties().emplace_back("skein.delay.max_steps", max_s);
  return p;
}

// `f` in a child: exit 0, or 2 after printing the DdsError (EXPECT_EXIT matches stderr).
template <typename F>
[[noreturn]] void orExit(F f) {
  try {
    f();
  } catch (const DdsError& e) {
    std::cerr << e.what() << std::endl;
    std::exit(2);
  }
  std::exit(0);
}

fdds::DomainParticipantQos udpQos(std::uint32_t peers_range, std::uint32_t peer_port) {
  fdds::DomainParticipantQos qos;
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->maxInitialPeersRange = peers_range;
  qos.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  peer.port = peer_port;
  qos.wire_protocol().builtin.initialPeersList.push_back(peer);
  return qos;
}

}  // namespace

TEST(DdsProfileChecks, ASkeinPropertyGivenTwiceIsRefusedNamingBothValues) {
  PropertyPolicy p = model("0", "2");
  p.properties().emplace_back("skein.delay.max_steps", "5");
  const std::string msg = refusal(p);
  EXPECT_NE(msg.find("f.xml: delay_model property 'skein.delay.max_steps' is given twice, with values "
                     "'2' and '5'"),
            std::string::npos)
      << msg;
  PropertyPolicy other = model("0", "2");
  other.properties().emplace_back("fastdds.other", "1");
  other.properties().emplace_back("fastdds.other", "2");
  EXPECT_EQ(refusal(other), "") << "only skein.* properties are ours to judge";
}

TEST(DdsProfileChecks, TheDelayModelHasTheScenariosRanges) {
  EXPECT_NE(refusal(model("0", "21")).find("'21': expected an integer >= min_steps (0) and <= 20"),
            std::string::npos);
  EXPECT_NE(refusal(model("-1", "2")).find("'-1': expected an integer in [0, 20]"), std::string::npos);
  PropertyPolicy drop = model("0", "2");
  drop.properties().emplace_back("skein.delay.drop_probability", "1.5");
  EXPECT_NE(refusal(drop).find("'1.5': expected a number in [0, 1]"), std::string::npos);
}

TEST(DdsProfileChecks, AHistoryDepthBelowOneIsRefusedNamingTheProfile) {
  for (const char* depth : {"-5", "0"}) {
    SCOPED_TRACE(depth);
    char tmpl[] = "/tmp/skein_depth_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    const fs::path dir = tmpl;
    std::string endpoints = readText(kDeploy / "qos/endpoints.xml");
    const auto at = endpoints.find("<depth>1</depth>", endpoints.find("profile_name=\"status_writer\""));
    ASSERT_NE(at, std::string::npos);
    endpoints.replace(at, 16, std::string("<depth>") + depth + "</depth>");
    std::ofstream(dir / "endpoints.xml") << endpoints;
    std::ofstream(dir / "ideal.xml") << readText(kDeploy / "qos/ideal.xml");
    const std::string qos_file = (dir / "ideal.xml").string();
    EXPECT_EXIT(orExit([&] { delayModelFromQosFile(qos_file); }), ::testing::ExitedWithCode(2),
                std::string("endpoints.xml: status_writer: history depth ") + depth +
                    ": expected an integer >= 1");
    fs::remove_all(dir);
  }
}

TEST(DdsProfileChecks, AParticipantThatCouldFindNoPeerIsNamedWithTheReason) {
  EXPECT_EQ(peerDiscoveryProblem(udpQos(72, 0)), "");
  EXPECT_EQ(peerDiscoveryProblem(udpQos(0, 7410)), "") << "a peer with its port needs no range";
  EXPECT_NE(peerDiscoveryProblem(udpQos(0, 0)).find("maxInitialPeersRange 0 in every transport: the initial "
                                                    "peer 127.0.0.1 has no port"),
            std::string::npos);
  fdds::DomainParticipantQos no_peers = udpQos(72, 0);
  no_peers.wire_protocol().builtin.initialPeersList.clear();
  EXPECT_EQ(peerDiscoveryProblem(no_peers), "") << "multicast discovery on a LAN (lan.xml)";
  auto* udp = dynamic_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(
      no_peers.transport().user_transports[0].get());
  udp->interfaceWhiteList = {"127.0.0.1"};
  EXPECT_NE(peerDiscoveryProblem(no_peers).find("no initialPeersList, and every transport is whitelisted to "
                                                "loopback"),
            std::string::npos);
  fdds::DomainParticipantQos builtin;
  EXPECT_NE(peerDiscoveryProblem(builtin).find("useBuiltinTransports false"), std::string::npos);
  fdds::DomainParticipantQos client = udpQos(72, 0);
  client.wire_protocol().builtin.discovery_config.discoveryProtocol =
      eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
  if (std::getenv("ROS_DISCOVERY_SERVER") == nullptr)
    EXPECT_NE(peerDiscoveryProblem(client).find("CLIENT without a discoveryServersList"), std::string::npos);
}

TEST(DdsProfileChecks, EveryShippedParticipantProfilePasses) {
  for (const char* name : {"loopback", "lan", "discovery-server", "hosts-peers", "hosts-discovery-server"}) {
    const std::string file = (kDeploy / "dds" / (std::string(name) + ".xml")).string();
    SCOPED_TRACE(file);
    EXPECT_EXIT(orExit([&] {
                  loadProfileFile(file, "--dds");
                  participantQosFromProfile(file);
                }),
                ::testing::ExitedWithCode(0), "");
  }
}

TEST(DdsProfileChecks, AReaderMulticastGroupIsAnIPv4GroupOffLoopbackOnly) {
  fdds::DomainParticipantQos qos = udpQos(72, 0);
  EXPECT_TRUE(readerMulticastGroups(qos).empty());
  qos.properties().properties().emplace_back("skein.multicast.tick", "239.255.0.2");
  qos.properties().properties().emplace_back("fastdds.other", "x");
  const auto groups = readerMulticastGroups(qos);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups.at("tick"), "239.255.0.2");
  auto refused = [](fdds::DomainParticipantQos q) -> std::string {
    try {
      readerMulticastGroups(q);
    } catch (const DdsError& e) {
      return e.what();
    }
    return "";
  };
  for (const char* bad : {"10.77.77.1", "240.0.0.1", "239.255.0", "group"}) {
    fdds::DomainParticipantQos q = udpQos(72, 0);
    q.properties().properties().emplace_back("skein.multicast.tick", bad);
    EXPECT_NE(refused(q).find(std::string("skein.multicast.tick = '") + bad +
                              "': not an IPv4 multicast group (224.0.0.0/4)"),
              std::string::npos)
        << bad;
  }
  fdds::DomainParticipantQos control = udpQos(72, 0);
  control.properties().properties().emplace_back("skein.multicast.tick", "224.0.0.22");
  EXPECT_NE(refused(control).find("link-local control block"), std::string::npos);
  // On a loopback-only profile it would leave through the host's route to 224.0.0.0/4.
  fdds::DomainParticipantQos lo = qos;
  dynamic_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(lo.transport().user_transports[0].get())
      ->interfaceWhiteList = {"127.0.0.1"};
  EXPECT_NE(refused(lo).find("every UDP/TCP transport is whitelisted to loopback"), std::string::npos);
  // Shared memory beside it carries no multicast: still loopback only (discovery-server.xml's mix).
  lo.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  EXPECT_NE(refused(lo).find("every UDP/TCP transport is whitelisted to loopback"), std::string::npos);
}

TEST(DdsProfileChecks, TicksGoToAGroupAcrossHostsAndNeverOnLoopback) {
  // lan.xml and hosts-discovery-server.xml send the lockstep tick once to a group; loopback.xml,
  // discovery-server.xml (one machine) and hosts-peers.xml (a LAN without multicast) never.
  for (const auto& [name, group] : std::vector<std::pair<std::string, std::string>>{
           {"lan", "239.255.0.2"}, {"hosts-discovery-server", "239.255.0.2"}, {"loopback", ""},
           {"discovery-server", ""}, {"hosts-peers", ""}}) {
    const std::string file = (kDeploy / "dds" / (name + ".xml")).string();
    SCOPED_TRACE(file);
    EXPECT_EXIT(orExit([&] {
                  loadProfileFile(file, "--dds");
                  const auto groups = readerMulticastGroups(participantQosFromProfile(file));
                  const auto tick = groups.find("tick");
                  if ((tick == groups.end() ? "" : tick->second) != group || groups.size() > 1)
                    throw DdsError("groups not as expected");
                }),
                ::testing::ExitedWithCode(0), "");
  }
}

TEST(DdsProfileChecks, SocketBuffersTheKernelCapsLowerAreNamed) {
  fdds::DomainParticipantQos qos;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->receiveBufferSize = 4194304;
  udp->sendBufferSize = 1048576;
  qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  qos.transport().user_transports.push_back(udp);
  EXPECT_TRUE(socketBufferShortfalls(qos, 4194304, 4194304).empty());
  EXPECT_TRUE(socketBufferShortfalls(qos, -1, -1).empty());  // limits unknown: nothing said
  const auto both = socketBufferShortfalls(qos, 212992, 212992);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_NE(both[0].find("transport #2 (UDP) receiveBufferSize 4194304 B exceeds net.core.rmem_max = 212992 B"),
            std::string::npos)
      << both[0];
  EXPECT_NE(both[1].find("sendBufferSize 1048576 B exceeds net.core.wmem_max = 212992 B"), std::string::npos)
      << both[1];
  const auto receive = socketBufferShortfalls(qos, 212992, 1048576);
  ASSERT_EQ(receive.size(), 1u);
  EXPECT_NE(receive[0].find("sysctl -w net.core.rmem_max=4194304"), std::string::npos) << receive[0];
}

TEST(DdsProfileChecks, UdpProfilesAcrossHostsAskForFourMegabyteBuffers) {
  // The host profiles carry the fleet's UDP traffic: 4 MB each way (a step's telemetry of 100
  // agents in the ground station's socket). The one-machine profiles keep the kernel's default:
  // discovery-server.xml's user data takes shared memory, loopback.xml flies small fleets.
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::uint32_t>>{
           {"lan", 4194304}, {"hosts-peers", 4194304}, {"hosts-discovery-server", 4194304}, {"loopback", 0},
           {"discovery-server", 0}}) {
    const std::string file = (kDeploy / "dds" / (name + ".xml")).string();
    SCOPED_TRACE(file);
    const std::uint32_t want = bytes;
    EXPECT_EXIT(orExit([&] {
                  loadProfileFile(file, "--dds");
                  const fdds::DomainParticipantQos qos = participantQosFromProfile(file);
                  int udp_transports = 0;
                  for (const auto& t : qos.transport().user_transports) {
                    const auto* udp = dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(t.get());
                    if (!udp) continue;
                    ++udp_transports;
                    if (udp->receiveBufferSize != want || udp->sendBufferSize != want)
                      throw DdsError("buffers " + std::to_string(udp->receiveBufferSize) + "/" +
                                     std::to_string(udp->sendBufferSize));
                  }
                  if (udp_transports == 0) throw DdsError("no UDPv4 transport");
                }),
                ::testing::ExitedWithCode(0), "");
  }
}
