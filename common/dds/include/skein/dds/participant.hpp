#pragma once
// The participant (always from the "skein_participant" profile, never Fast DDS's built-in
// transports), its topics, and endpoints created from the QoS profiles.
#include <functional>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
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
#include "skein/sender_key.hpp"
#include "skein/dds/type_support.hpp"

namespace skein::dds {

namespace fdds = eprosima::fastdds::dds;

// The QoS of the loaded "skein_participant" profile of `dds_file`, checked against
// peerDiscoveryProblem (never Fast DDS's built-in transports): throws DdsError naming the file
// and the reason. Opens nothing (the fuzzers use it).
fdds::DomainParticipantQos participantQosFromProfile(const std::string& dds_file);

// Where an endpoint lives: domain-wide (the mission, the agents' status) or in the run's
// partition (runPartition, topics.hpp; joinRun first).
enum class Scope { kDomain, kRun };

// One DomainParticipant of the "skein_participant" profile with a publisher and a subscriber,
// and once it joined a run, a second pair in the run's partition.
// Destroy it before the listeners it was given.
class Participant {
 public:
  // The profile files must be loaded. Throws DdsError when the participant cannot be created or
  // its profile could not find peers (participantQosFromProfile).
  Participant(int domain_id, const std::string& dds_file);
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

 private:
  fdds::Topic* createTopic(fdds::TypeSupport& type, const char* name);
  int domain_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::Publisher* run_publisher_ = nullptr;
  fdds::Subscriber* run_subscriber_ = nullptr;
};

// The participant that wrote a sample (from its writer's handle).
SenderKey senderOf(const fdds::InstanceHandle_t& publication);
// Why a participant of this QoS could not find its peers ("" when it can): Fast DDS's built-in
// transports or none; SIMPLE discovery whose port-less initial peers expand to no port
// (maxInitialPeersRange 0), or without initial peers over loopback-only transports (multicast
// does not travel there); a discovery client without a server.
std::string peerDiscoveryProblem(const fdds::DomainParticipantQos& qos);

int matchedReaders(fdds::DataWriter* w);   // current_count of the publication-matched status
int matchedWriters(fdds::DataReader* r);   // current_count of the subscription-matched status

// Names a writer for logs: its GUID.
std::string handleText(const fdds::InstanceHandle_t& h);

}  // namespace skein::dds
