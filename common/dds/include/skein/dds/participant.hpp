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
#include "skein/dds/type_support.hpp"

namespace skein::dds {

namespace fdds = eprosima::fastdds::dds;

// The QoS of the loaded "skein_participant" profile of `dds_file`, checked: throws DdsError when
// there is none or it would use Fast DDS's built-in transports. Opens nothing (the fuzzers use it).
fdds::DomainParticipantQos participantQosFromProfile(const std::string& dds_file);

// One DomainParticipant of the "skein_participant" profile with a publisher and a subscriber.
// Destroy it before the listeners it was given.
class Participant {
 public:
  // The profile files must be loaded. Throws DdsError when the participant cannot be created or
  // its profile would use Fast DDS's built-in transports.
  Participant(int domain_id, const std::string& dds_file);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <typename PubSubType>
  fdds::Topic* topic(const char* name) {
    fdds::TypeSupport type(new CheckedTypeSupport<PubSubType>());
    return createTopic(type, name);
  }
  // "<profile>_writer" / "<profile>_reader" of the QoS file; `tweak` may adjust the QoS.
  fdds::DataWriter* writer(fdds::Topic* topic, const std::string& profile,
                           fdds::DataWriterListener* listener = nullptr,
                           const std::function<void(fdds::DataWriterQos&)>& tweak = {});
  fdds::DataReader* reader(fdds::Topic* topic, const std::string& profile,
                           fdds::DataReaderListener* listener,
                           const std::function<void(fdds::DataReaderQos&)>& tweak = {});
  fdds::DomainParticipant* get() { return participant_; }
  int domain() const { return domain_; }

 private:
  fdds::Topic* createTopic(fdds::TypeSupport& type, const char* name);
  int domain_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

int matchedReaders(fdds::DataWriter* w);   // current_count of the publication-matched status
int matchedWriters(fdds::DataReader* r);   // current_count of the subscription-matched status

// Names a writer for logs: its GUID.
std::string handleText(const fdds::InstanceHandle_t& h);

}  // namespace skein::dds
