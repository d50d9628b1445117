#pragma once
// The participant (always from the "skein_participant" profile, never Fast DDS's built-in
// transports), its topics, and endpoints created from the QoS profiles.
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "skein/dds/error.hpp"
#include "skein/protocol/sender_key.hpp"
#include "skein/dds/type_support.hpp"

namespace skein::dds {

namespace fdds = eprosima::fastdds::dds;

// The QoS of the loaded "skein_participant" profile of `dds_file`, checked against
// peerDiscoveryProblem (never Fast DDS's built-in transports): throws DdsError naming the file
// and the reason. Opens nothing (the fuzzers use it).
fdds::DomainParticipantQos participantQosFromProfile(const std::string& dds_file);

// Where an endpoint lives: domain-wide (the mission), in the run's partition (runPartition,
// topics.hpp; joinRun first), or, for what a UAV writes in its own name, in that UAV's partitions
// (security.hpp; speakAs first): kUav domain-wide (the status), kRunUav in the run. Readers of
// kRun and kRunUav hear the run's and every UAV's run partition, readers of kUav every UAV's.
enum class Scope { kDomain, kRun, kUav, kRunUav };

// The UAV each remote writer may speak for, from its partitions as discovery announced them
// (Fast DDS reports a writer before it matches it, so before any of its samples).
class WriterSpeakers : public fdds::DomainParticipantListener {
 public:
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  // "" when a writer may publish UAV `uav_id`'s sample, else why not.
  std::string mismatch(const fdds::InstanceHandle_t& publication, int uav_id) const;

 private:
  mutable std::mutex m_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::optional<int>> uav_of_;
};

// One DomainParticipant of the "skein_participant" profile with a publisher and a subscriber,
// and once it joined a run, a second pair in the run's partition.
// Destroy it before the listeners it was given.
class Participant {
 public:
  // The profile files must be loaded. Throws DdsError when the participant cannot be created or
  // its profile could not find peers (participantQosFromProfile). With `security_dir`, DDS
  // Security from its files (security.hpp addSecurity).
  Participant(int domain_id, const std::string& dds_file, const std::string& security_dir = "");
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <typename PubSubType>
  fdds::Topic* topic(const char* name) {
    fdds::TypeSupport type(new CheckedTypeSupport<PubSubType>());
    return createTopic(type, name);
  }
  // The publisher and subscriber of run `run_id`'s partition (once: a participant flies one run).
  void joinRun(std::uint64_t run_id);
  // This participant writes Scope::kUav / kRunUav endpoints as UAV `uav_id` (once).
  void speakAs(int uav_id);
  // "" when the writer of a received sample may speak for UAV `uav_id`: it has no UAV partition
  // (the ground station's) or that UAV's; else why not (a sample to drop).
  std::string speakerMismatch(const fdds::InstanceHandle_t& publication, int uav_id) const {
    return speakers_.mismatch(publication, uav_id);
  }
  // "<profile>_writer" / "<profile>_reader" of the QoS file; `tweak` may adjust the QoS.
  fdds::DataWriter* writer(fdds::Topic* topic, const std::string& profile,
                           fdds::DataWriterListener* listener = nullptr,
                           const std::function<void(fdds::DataWriterQos&)>& tweak = {},
                           Scope scope = Scope::kDomain);
  fdds::DataReader* reader(fdds::Topic* topic, const std::string& profile,
                           fdds::DataReaderListener* listener,
                           const std::function<void(fdds::DataReaderQos&)>& tweak = {},
                           Scope scope = Scope::kDomain);
  fdds::DomainParticipant* get() { return participant_; }
  // This participant's GUID prefix (what SenderKey holds).
  SenderKey key() const;
  int domain() const { return domain_; }
  // The profile's socket buffers this host's kernel caps lower (socketBufferShortfalls), each
  // naming the --dds file: for the program to warn of (this glue does not log).
  const std::vector<std::string>& bufferShortfalls() const { return buffer_shortfalls_; }

 private:
  fdds::Topic* createTopic(fdds::TypeSupport& type, const char* name);
  fdds::Publisher* publisherOf(Scope scope, const std::string& name);
  fdds::Subscriber* subscriberOf(Scope scope, const std::string& name);
  WriterSpeakers speakers_;  // before participant_: it is the participant's listener
  int domain_;
  std::map<std::string, std::string> multicast_groups_;  // readerMulticastGroups of the profile
  std::vector<std::string> buffer_shortfalls_;           // socketBufferShortfalls on this host
  std::optional<int> uav_id_;
  std::string run_partition_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::Publisher* run_publisher_ = nullptr;
  fdds::Subscriber* run_subscriber_ = nullptr;
  fdds::Publisher* uav_publisher_ = nullptr;
  fdds::Subscriber* uav_subscriber_ = nullptr;
  fdds::Publisher* run_uav_publisher_ = nullptr;
};

// The participant that wrote a sample (from its writer's handle).
SenderKey senderOf(const fdds::InstanceHandle_t& publication);
// Why a participant of this QoS could not find its peers ("" when it can): Fast DDS's built-in
// transports or none; SIMPLE discovery whose port-less initial peers expand to no port
// (maxInitialPeersRange 0), or without initial peers over loopback-only transports (multicast
// does not travel there); a discovery client without a server.
std::string peerDiscoveryProblem(const fdds::DomainParticipantQos& qos);

// Readers of a profile that also listen on a multicast group: the participant profile's
// properties "skein.multicast.<profile>" = IPv4 group (e.g. skein.multicast.tick = 239.255.0.2
// in deploy/dds/lan.xml). A writer with many such readers then sends a sample once to the group
// instead of once to each reader (lockstep ticks across hosts). The port is RTPS's default user
// multicast port of the domain, 7401 + 250 d. Profile -> group; throws DdsError naming the
// property and value for anything but a 224.0.0.0/4 address, or on loopback-only transports.
inline constexpr const char* kReaderMulticastProperty = "skein.multicast.";
std::map<std::string, std::string> readerMulticastGroups(const fdds::DomainParticipantQos& qos);

// Socket buffers a profile's UDP/TCP transports ask for (sendBufferSize, receiveBufferSize) that
// the kernel caps lower: Linux grants at most net.core.wmem_max / rmem_max (bytes) without a word,
// and a buffer too small for a step's burst (100 telemetries at the ground station) drops
// datagrams that only the next heartbeat repairs. One line per such buffer, naming transport,
// value and limit; empty when all fit. Limits <= 0: unknown, nothing checked.
std::vector<std::string> socketBufferShortfalls(const fdds::DomainParticipantQos& qos, long rmem_max_bytes,
                                                long wmem_max_bytes);
// /proc/sys/net/core/{r,w}mem_max of this host, -1 where unreadable.
long kernelSocketBufferMax(const char* which);

// Sets a KEEP_LAST endpoint's depth and the per-instance and total sample limits with it
// (max_instances unchanged; unlimited instances, <= 0, leave the total unlimited too).
template <typename Qos>
void setHistoryDepth(Qos& q, int depth) {
  q.history().depth = depth;
  q.resource_limits().max_samples_per_instance = depth;
  const int instances = q.resource_limits().max_instances;
  q.resource_limits().max_samples = instances > 0 ? depth * instances : -1;
}

int matchedReaders(fdds::DataWriter* w);   // current_count of the publication-matched status
int matchedWriters(fdds::DataReader* r);   // current_count of the subscription-matched status

// Names a writer for logs: its GUID.
std::string handleText(const fdds::InstanceHandle_t& h);

}  // namespace skein::dds
