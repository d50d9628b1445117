#include "skein/dds/participant.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "skein/dds/topics.hpp"

namespace skein::dds {

using eprosima::fastrtps::types::ReturnCode_t;

Participant::Participant(int domain_id, const std::string& dds_file) : domain_(domain_id) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Never Fast DDS's built-in transports (UDP on every interface, multicast discovery), and
  // never a profile that cannot find its peers.
  participantQosFromProfile(dds_file);
  participant_ = factory->create_participant_with_profile(domain_id, kParticipantProfile);
  if (!participant_)
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(domain_id) +
                   " from profile '" + kParticipantProfile + "' of " + dds_file);
  if (participant_->get_qos().transport().use_builtin_transports) {
    factory->delete_participant(participant_);
    participant_ = nullptr;
    throw DdsError("--dds " + dds_file + ": the participant came up with built-in transports");
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    participant_ = nullptr;
    throw DdsError("cannot create the DDS publisher/subscriber");
  }
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::createTopic(fdds::TypeSupport& type, const char* name) {
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    throw DdsError(std::string("cannot register the DDS type of topic ") + name);
  fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError(std::string("cannot create DDS topic ") + name);
  return t;
}

void Participant::joinRun(std::uint64_t run_id) {
  if (run_publisher_) throw std::logic_error("a participant joins one run");
  const std::string partition = runPartition(run_id);
  fdds::PublisherQos pub_qos = fdds::PUBLISHER_QOS_DEFAULT;
  pub_qos.partition().push_back(partition.c_str());
  fdds::SubscriberQos sub_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  sub_qos.partition().push_back(partition.c_str());
  run_publisher_ = participant_->create_publisher(pub_qos);
  run_subscriber_ = participant_->create_subscriber(sub_qos);
  if (!run_publisher_ || !run_subscriber_)
    throw DdsError("cannot create the DDS publisher/subscriber of partition " + partition);
}

SenderKey Participant::key() const {
  SenderKey k;
  const auto& prefix = participant_->guid().guidPrefix;
  std::copy(std::begin(prefix.value), std::end(prefix.value), k.bytes.begin());
  return k;
}

SenderKey senderOf(const fdds::InstanceHandle_t& publication) {
  SenderKey k;
  const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(publication);
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), k.bytes.begin());
  return k;
}

fdds::DataWriter* Participant::writer(fdds::Topic* topic, const std::string& profile,
                                      fdds::DataWriterListener* listener,
                                      const std::function<void(fdds::DataWriterQos&)>& tweak, Scope scope) {
  const std::string name = profile + "_writer";
  fdds::Publisher* publisher = scope == Scope::kRun ? run_publisher_ : publisher_;
  if (!publisher) throw std::logic_error("writer of profile '" + name + "': the participant joined no run");
  fdds::DataWriterQos qos;
  if (publisher->get_datawriter_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("QoS profile '" + name + "' not found (--qos file)");
  if (tweak) tweak(qos);
  fdds::DataWriter* w = publisher->create_datawriter(topic, qos, listener);
  if (!w) throw DdsError("cannot create the DDS writer of profile '" + name + "'");
  return w;
}

fdds::DataReader* Participant::reader(fdds::Topic* topic, const std::string& profile,
                                      fdds::DataReaderListener* listener,
                                      const std::function<void(fdds::DataReaderQos&)>& tweak, Scope scope) {
  const std::string name = profile + "_reader";
  fdds::Subscriber* subscriber = scope == Scope::kRun ? run_subscriber_ : subscriber_;
  if (!subscriber) throw std::logic_error("reader of profile '" + name + "': the participant joined no run");
  fdds::DataReaderQos qos;
  if (subscriber->get_datareader_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("QoS profile '" + name + "' not found (--qos file)");
  if (tweak) tweak(qos);
  fdds::DataReader* r = subscriber->create_datareader(topic, qos, listener);
  if (!r) throw DdsError("cannot create the DDS reader of profile '" + name + "'");
  return r;
}

int matchedReaders(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus s;
  if (!w || w->get_publication_matched_status(s) != ReturnCode_t::RETCODE_OK) return 0;
  return s.current_count;
}

int matchedWriters(fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus s;
  if (!r || r->get_subscription_matched_status(s) != ReturnCode_t::RETCODE_OK) return 0;
  return s.current_count;
}

std::string handleText(const fdds::InstanceHandle_t& h) {
  std::ostringstream os;
  os << h;
  return os.str();
}

}  // namespace skein::dds
