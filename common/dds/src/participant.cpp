#include "skein/dds/participant.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/utils/IPLocator.h>

#include "skein/dds/security.hpp"
#include "skein/dds/topics.hpp"

namespace skein::dds {

using eprosima::fastrtps::types::ReturnCode_t;

Participant::Participant(int domain_id, const std::string& dds_file, const std::string& security_dir)
    : domain_(domain_id) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Never Fast DDS's built-in transports (UDP on every interface, multicast discovery), and
  // never a profile that cannot find its peers.
  fdds::DomainParticipantQos qos = participantQosFromProfile(dds_file);
  try {
    multicast_groups_ = readerMulticastGroups(qos);
  } catch (const DdsError& e) {
    throw DdsError("--dds " + dds_file + ": " + e.what());
  }
  for (const std::string& shortfall :
       socketBufferShortfalls(qos, kernelSocketBufferMax("rmem_max"), kernelSocketBufferMax("wmem_max")))
    buffer_shortfalls_.push_back("--dds " + dds_file + ": " + shortfall);
  if (!security_dir.empty()) addSecurity(qos, security_dir);
  // The listener hears only discovery (no status: the endpoints have listeners of their own).
  participant_ = factory->create_participant(domain_id, qos, &speakers_, fdds::StatusMask::none());
  if (!participant_)
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(domain_id) +
                   " from profile '" + kParticipantProfile + "' of " + dds_file +
                   (security_dir.empty() ? std::string()
                                         : " with --security " + security_dir +
                                               " (a certificate that is expired, revoked or not of the CA, "
                                               "or permissions the CA did not sign?)"));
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

namespace {

fdds::Publisher* publisherIn(fdds::DomainParticipant* p, const std::string& partition) {
  fdds::PublisherQos qos = fdds::PUBLISHER_QOS_DEFAULT;
  qos.partition().push_back(partition.c_str());
  fdds::Publisher* pub = p->create_publisher(qos);
  if (!pub) throw DdsError("cannot create the DDS publisher of partition " + partition);
  return pub;
}

fdds::Subscriber* subscriberIn(fdds::DomainParticipant* p, const std::vector<std::string>& partitions) {
  fdds::SubscriberQos qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  for (const std::string& name : partitions) qos.partition().push_back(name.c_str());
  fdds::Subscriber* sub = p->create_subscriber(qos);
  if (!sub) throw DdsError("cannot create the DDS subscriber of partition " + partitions.front());
  return sub;
}

}  // namespace

void Participant::joinRun(std::uint64_t run_id) {
  if (run_publisher_) throw std::logic_error("a participant joins one run");
  run_partition_ = runPartition(run_id);
  run_publisher_ = publisherIn(participant_, run_partition_);
  run_subscriber_ = subscriberIn(participant_, {run_partition_, uavRunPartitions(run_partition_)});
}

void Participant::speakAs(int uav_id) {
  if (uav_id_) throw std::logic_error("a participant speaks as one UAV");
  uav_id_ = uav_id;
}

fdds::Publisher* Participant::publisherOf(Scope scope, const std::string& name) {
  if (scope == Scope::kDomain) return publisher_;
  if (!run_publisher_ && scope != Scope::kUav)
    throw std::logic_error("writer of profile '" + name + "': the participant joined no run");
  if (scope == Scope::kRun) return run_publisher_;
  if (!uav_id_) throw std::logic_error("writer of profile '" + name + "': the participant speaks as no UAV");
  fdds::Publisher*& pub = scope == Scope::kUav ? uav_publisher_ : run_uav_publisher_;
  if (!pub)
    pub = publisherIn(participant_, scope == Scope::kUav ? uavStatusPartition(*uav_id_)
                                                         : uavRunPartition(run_partition_, *uav_id_));
  return pub;
}

fdds::Subscriber* Participant::subscriberOf(Scope scope, const std::string& name) {
  if (scope == Scope::kDomain) return subscriber_;
  if (scope == Scope::kUav) {
    if (!uav_subscriber_) uav_subscriber_ = subscriberIn(participant_, {kUavStatusPartitions});
    return uav_subscriber_;
  }
  if (!run_subscriber_) throw std::logic_error("reader of profile '" + name + "': the participant joined no run");
  return run_subscriber_;
}

void WriterSpeakers::on_publisher_discovery(fdds::DomainParticipant*,
                                            eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
  if (info.status != Status::DISCOVERED_WRITER && info.status != Status::CHANGED_QOS_WRITER) return;
  const std::optional<int> uav = uavOfPartitions(info.info.m_qos.m_partition.getNames());
  std::lock_guard<std::mutex> lock(m_);
  uav_of_[info.info.guid()] = uav;
}

std::string WriterSpeakers::mismatch(const fdds::InstanceHandle_t& publication, int uav_id) const {
  const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(publication);
  std::lock_guard<std::mutex> lock(m_);
  const auto it = uav_of_.find(guid);
  // Not discovered: this participant's own writer (remote ones are discovered before they match).
  if (it == uav_of_.end() || !it->second || *it->second == uav_id) return "";
  return "writer " + handleText(publication) + " of UAV " + std::to_string(*it->second) +
         "'s partition spoke for UAV " + std::to_string(uav_id);
}

namespace {
std::string partitionText(const fdds::PartitionQosPolicy& p) {
  std::string out;
  for (const std::string& n : p.names()) out += (out.empty() ? "" : ",") + n;
  return out.empty() ? "(default)" : out;
}
}  // namespace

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
  fdds::Publisher* publisher = publisherOf(scope, name);
  fdds::DataWriterQos qos;
  if (publisher->get_datawriter_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("QoS profile '" + name + "' not found (--qos file)");
  if (tweak) tweak(qos);
  fdds::DataWriter* w = publisher->create_datawriter(topic, qos, listener);
  if (!w)
    throw DdsError("cannot create the DDS writer of profile '" + name + "' on topic " + topic->get_name() +
                   " in partition " + partitionText(publisher->get_qos().partition()) +
                   " (under --security: not in this participant's permissions?)");
  return w;
}

fdds::DataReader* Participant::reader(fdds::Topic* topic, const std::string& profile,
                                      fdds::DataReaderListener* listener,
                                      const std::function<void(fdds::DataReaderQos&)>& tweak, Scope scope) {
  const std::string name = profile + "_reader";
  fdds::Subscriber* subscriber = subscriberOf(scope, name);
  fdds::DataReaderQos qos;
  if (subscriber->get_datareader_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("QoS profile '" + name + "' not found (--qos file)");
  if (tweak) tweak(qos);
  if (const auto g = multicast_groups_.find(profile); g != multicast_groups_.end()) {
    // RTPS's user multicast port of the domain, from the profile's port parameters (PB + DG d + d2:
    // 7401 + 250 d by default).
    const auto& port = participant_->get_qos().wire_protocol().port;
    eprosima::fastrtps::rtps::Locator_t group;
    eprosima::fastrtps::rtps::IPLocator::createLocator(
        LOCATOR_KIND_UDPv4, g->second,
        port.portBase + port.domainIDGain * static_cast<std::uint32_t>(domain_) + port.offsetd2, group);
    qos.endpoint().multicast_locator_list.push_back(group);
  }
  fdds::DataReader* r = subscriber->create_datareader(topic, qos, listener);
  if (!r)
    throw DdsError("cannot create the DDS reader of profile '" + name + "' on topic " + topic->get_name() +
                   " in partition " + partitionText(subscriber->get_qos().partition()) +
                   " (under --security: not in this participant's permissions?)");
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
