// What a participant profile needs to find its peers at all, checked before anything starts:
// without it, a run waits its whole discovery timeout and then blames the UAVs that never
// appeared.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/SocketTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "skein/dds/participant.hpp"
#include "skein/dds/topics.hpp"

namespace skein::dds {

namespace {

using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::types::ReturnCode_t;

std::string transportProblem(const fdds::DomainParticipantQos& qos) {
  if (qos.transport().use_builtin_transports || qos.transport().user_transports.empty())
    return std::string("participant profile '") + kParticipantProfile +
           "' must set useBuiltinTransports false and list its userTransports";
  return {};
}

bool isLoopbackAddress(const std::string& a) { return a.rfind("127.", 0) == 0 || a == "::1"; }

// Every transport a UDP/TCP socket transport whitelisted to loopback addresses only (shared
// memory, which carries discovery between the processes of a host, is none).
bool loopbackOnly(const fdds::DomainParticipantQos& qos) {
  for (const auto& t : qos.transport().user_transports) {
    const auto* socket = dynamic_cast<const eprosima::fastdds::rtps::SocketTransportDescriptor*>(t.get());
    if (socket == nullptr || socket->interfaceWhiteList.empty()) return false;
    for (const std::string& a : socket->interfaceWhiteList)
      if (!isLoopbackAddress(a)) return false;
  }
  return true;
}

// SIMPLE discovery announces to every initial peer (none: Fast DDS's multicast default); one without a port stands for the
// well-known ports of participant ids 0 .. maxInitialPeersRange - 1 of the transports.
std::string simpleProblem(const fdds::DomainParticipantQos& qos) {
  const auto& peers = qos.wire_protocol().builtin.initialPeersList;
  if (peers.empty() && loopbackOnly(qos))
    return "no initialPeersList, and every transport is whitelisted to loopback: SIMPLE discovery "
           "would announce to the multicast group 239.255.0.1, which loopback does not carry "
           "(list 127.0.0.1 as an initial peer, as deploy/dds/loopback.xml does)";
  bool portless = false;
  std::string portless_address;
  for (const Locator_t& l : peers) {
    if (l.port != 0) continue;
    portless = true;
    portless_address = eprosima::fastrtps::rtps::IPLocator::ip_to_string(l);
  }
  if (!portless) return {};
  std::uint32_t range = 0;
  for (const auto& t : qos.transport().user_transports) range = std::max(range, t->maxInitialPeersRange);
  if (range > 0) return {};
  return "maxInitialPeersRange 0 in every transport: the initial peer " + portless_address +
         " has no port, so discovery announces to no participant (expected at least 1, one port "
         "per Skein process on that host)";
}

std::string clientProblem(const fdds::DomainParticipantQos& qos) {
  if (!qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers.empty()) return {};
  if (std::getenv("ROS_DISCOVERY_SERVER") != nullptr) return {};  // Fast DDS fills the list from it
  return "discoveryProtocol CLIENT without a discoveryServersList: there is no server to find "
         "peers through";
}

// At least one UDP/TCP socket transport, and every one whitelisted to loopback addresses only
// (shared memory, which carries no multicast, is left out): nothing may leave the machine.
bool socketsLoopbackOnly(const fdds::DomainParticipantQos& qos) {
  bool any = false;
  for (const auto& t : qos.transport().user_transports) {
    const auto* socket = dynamic_cast<const eprosima::fastdds::rtps::SocketTransportDescriptor*>(t.get());
    if (socket == nullptr) continue;
    any = true;
    if (socket->interfaceWhiteList.empty()) return false;
    for (const std::string& a : socket->interfaceWhiteList)
      if (!isLoopbackAddress(a)) return false;
  }
  return any;
}

bool isIPv4Multicast(const std::string& a) {
  if (!eprosima::fastrtps::rtps::IPLocator::isIPv4(a)) return false;
  const int first = std::atoi(a.c_str());
  return first >= 224 && first <= 239;
}

}  // namespace

std::map<std::string, std::string> readerMulticastGroups(const fdds::DomainParticipantQos& qos) {
  std::map<std::string, std::string> groups;
  const std::string prefix = kReaderMulticastProperty;
  for (const auto& p : qos.properties().properties()) {
    if (p.name().rfind(prefix, 0) != 0) continue;
    const std::string profile = p.name().substr(prefix.size());
    if (profile.empty())
      throw DdsError("property " + p.name() + ": no reader profile after '" + prefix + "'");
    if (!isIPv4Multicast(p.value()))
      throw DdsError("property " + p.name() + " = '" + p.value() + "': not an IPv4 multicast group (224.0.0.0/4)");
    if (p.value().rfind("224.0.0.", 0) == 0)
      throw DdsError("property " + p.name() + " = '" + p.value() +
                     "': a group of the link-local control block 224.0.0.0/24 (routers' protocols)");
    if (socketsLoopbackOnly(qos))
      throw DdsError("property " + p.name() + " = '" + p.value() +
                     "': every UDP/TCP transport is whitelisted to loopback, where Skein sends no multicast");
    groups[profile] = p.value();
  }
  return groups;
}

std::string peerDiscoveryProblem(const fdds::DomainParticipantQos& qos) {
  if (std::string why = transportProblem(qos); !why.empty()) return why;
  switch (qos.wire_protocol().builtin.discovery_config.discoveryProtocol) {
    case DiscoveryProtocol_t::SIMPLE: return simpleProblem(qos);
    case DiscoveryProtocol_t::CLIENT:
    case DiscoveryProtocol_t::SUPER_CLIENT: return clientProblem(qos);
    default: return {};
  }
}

std::vector<std::string> socketBufferShortfalls(const fdds::DomainParticipantQos& qos, long rmem_max_bytes,
                                                long wmem_max_bytes) {
  std::vector<std::string> out;
  auto check = [&out](const std::string& transport, const char* field, std::uint32_t asked, long limit,
                      const char* sysctl) {
    if (limit <= 0 || asked <= static_cast<std::uint64_t>(limit)) return;
    out.push_back("transport " + transport + " " + field + " " + std::to_string(asked) + " B exceeds " + sysctl +
                  " = " + std::to_string(limit) + " B, which the kernel caps it to (raise it: sysctl -w " + sysctl +
                  "=" + std::to_string(asked) + ", or install deploy/systemd/90-skein-udp.conf)");
  };
  const auto& transports = qos.transport().user_transports;
  for (std::size_t i = 0; i < transports.size(); ++i) {
    const auto* socket = dynamic_cast<const eprosima::fastdds::rtps::SocketTransportDescriptor*>(transports[i].get());
    if (socket == nullptr) continue;
    // The XML transport_id is not kept in the descriptor: its place in userTransports and kind.
    const bool udp = dynamic_cast<const eprosima::fastdds::rtps::UDPTransportDescriptor*>(socket) != nullptr;
    const std::string name = "#" + std::to_string(i + 1) + (udp ? " (UDP)" : " (TCP)");
    check(name, "receiveBufferSize", socket->receiveBufferSize, rmem_max_bytes, "net.core.rmem_max");
    check(name, "sendBufferSize", socket->sendBufferSize, wmem_max_bytes, "net.core.wmem_max");
  }
  return out;
}

long kernelSocketBufferMax(const char* which) {
  std::ifstream in(std::string("/proc/sys/net/core/") + which);
  long v = -1;
  return (in >> v) ? v : -1;
}

fdds::DomainParticipantQos participantQosFromProfile(const std::string& dds_file) {
  fdds::DomainParticipantQos qos;
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
          kParticipantProfile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("--dds " + dds_file + ": no participant profile '" + kParticipantProfile + "'");
  if (const std::string why = peerDiscoveryProblem(qos); !why.empty())
    throw DdsError("--dds " + dds_file + ": " + why);
  return qos;
}


}  // namespace skein::dds
