#include "skein/dds/participant.hpp"

#include <sstream>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "skein/dds/topics.hpp"

namespace skein::dds {

using eprosima::fastrtps::types::ReturnCode_t;

fdds::DomainParticipantQos participantQosFromProfile(const std::string& dds_file) {
  fdds::DomainParticipantQos qos;
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
          kParticipantProfile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("--dds " + dds_file + ": no participant profile '" + kParticipantProfile + "'");
  // Never Fast DDS's built-in transports (UDP on every interface, multicast discovery).
  if (qos.transport().use_builtin_transports || qos.transport().user_transports.empty())
    throw DdsError("--dds " + dds_file + ": participant profile '" + kParticipantProfile +
                   "' must set useBuiltinTransports false and list its userTransports");
  return qos;
}

Participant::Participant(int domain_id, const std::string& dds_file) : domain_(domain_id) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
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

fdds::DataWriter* Participant::writer(fdds::Topic* topic, const std::string& profile,
                                      fdds::DataWriterListener* listener,
                                      const std::function<void(fdds::DataWriterQos&)>& tweak) {
  const std::string name = profile + "_writer";
  fdds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("QoS profile '" + name + "' not found (--qos file)");
  if (tweak) tweak(qos);
  fdds::DataWriter* w = publisher_->create_datawriter(topic, qos, listener);
  if (!w) throw DdsError("cannot create the DDS writer of profile '" + name + "'");
  return w;
}

fdds::DataReader* Participant::reader(fdds::Topic* topic, const std::string& profile,
                                      fdds::DataReaderListener* listener,
                                      const std::function<void(fdds::DataReaderQos&)>& tweak) {
  const std::string name = profile + "_reader";
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("QoS profile '" + name + "' not found (--qos file)");
  if (tweak) tweak(qos);
  fdds::DataReader* r = subscriber_->create_datareader(topic, qos, listener);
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
