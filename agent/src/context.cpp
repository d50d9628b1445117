#include "skein/dds/context.hpp"

#include <pthread.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/attributes/PropertyPolicy.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "skein/dds/topics.hpp"

namespace skein::dds {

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

void checkQosProfiles(const std::string& qos_file) {
  loadQosFiles(qos_file);
  const std::string endpoints = endpointsFileFor(qos_file);
  for (const char* p : kSkeinProfiles) {
    eprosima::fastrtps::PublisherAttributes pub;
    eprosima::fastrtps::SubscriberAttributes sub;
    const std::string w = std::string(p) + "_writer", r = std::string(p) + "_reader";
    if (xml::XMLProfileManager::fillPublisherAttributes(w, pub, false) != xml::XMLP_ret::XML_OK)
      throw DdsError(endpoints + ": no data_writer profile '" + w + "'");
    if (xml::XMLProfileManager::fillSubscriberAttributes(r, sub, false) != xml::XMLP_ret::XML_OK)
      throw DdsError(endpoints + ": no data_reader profile '" + r + "'");
  }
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

DelayModelParams delayModelFromProperties(const eprosima::fastrtps::rtps::PropertyPolicy& props,
                                          const std::string& source) {
  using eprosima::fastrtps::rtps::PropertyPolicyHelper;
  auto where = [&](const char* key) {
    return source + ": " + kDelayModelProfile + " property '" + key + "'";
  };
  auto text = [&](const char* key, bool required) -> const std::string* {
    const std::string* v = PropertyPolicyHelper::find_property(props, key);
    if (!v && required) throw DdsError(where(key) + " is missing");
    return v;
  };
  DelayModelParams d;
  const std::string* min_s = text(kDelayMinProperty, true);
  const std::string* max_s = text(kDelayMaxProperty, true);
  if (!parseNumber(*min_s, d.min_steps) || d.min_steps < 0 || d.min_steps > kMaxDelaySteps)
    throw DdsError(where(kDelayMinProperty) + ": value '" + *min_s + "': expected an integer in [0, 20]");
  if (!parseNumber(*max_s, d.max_steps) || d.max_steps < d.min_steps || d.max_steps > kMaxDelaySteps)
    throw DdsError(where(kDelayMaxProperty) + ": value '" + *max_s +
                   "': expected an integer in [min_steps, 20]");
  if (const std::string* drop = text(kDropProperty, false)) {
    if (!parseNumber(*drop, d.drop_probability) || !std::isfinite(d.drop_probability) ||
        d.drop_probability < 0 || d.drop_probability > 1)
      throw DdsError(where(kDropProperty) + ": value '" + *drop + "': expected a number in [0, 1]");
  }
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

std::filesystem::path executableDir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::filesystem::current_path(ec);
  return exe.parent_path();
}

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

std::string findDeployFile(const std::string& relative) {
  const std::filesystem::path candidates[] = {
      executableDir() / ".." / ".." / "deploy" / relative,
      std::filesystem::current_path() / "deploy" / relative};
  std::string tried;
  for (const auto& c : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec))
      return std::filesystem::weakly_canonical(c, ec).string();
    tried += (tried.empty() ? "" : ", ") + c.lexically_normal().string();
  }
  throw DdsError("cannot find deploy/" + relative + " (looked at " + tried + ")");
}

void Wakeup::notify() {
  {
    std::lock_guard<std::mutex> lock(m_);
    ++seq_;
  }
  cv_.notify_all();
}

namespace {
thread_local bool t_holds_work = false;  // this thread holds some Wakeup's work lock
}

void Wakeup::dataArrived() {
  if (t_holds_work) {
    // Delivered by the work owner's own write (intraprocess, e.g. an agent's own plan): count it
    // without a futex wake; the owner pumps it later (the main thread's next waitUntil returns
    // at once, a listener's leftovers wait for the next pump).
    std::lock_guard<std::mutex> lock(m_);
    ++seq_;
    return;
  }
  {
    std::unique_lock<std::mutex> work(work_, std::try_to_lock);
    if (work.owns_lock() && handler_) {
      t_holds_work = true;
      const bool wake = handler_();
      t_holds_work = false;
      if (!wake) return;
    }
  }
  notify();
}

void Wakeup::holdWork() {
  work_.lock();
  t_holds_work = true;
}

void Wakeup::setInlineHandler(std::function<bool()> handler) { handler_ = std::move(handler); }

bool Wakeup::releaseWork() {
  if (!t_holds_work) return false;
  t_holds_work = false;
  work_.unlock();
  return true;
}

void Wakeup::reacquireWork() {
  work_.lock();
  t_holds_work = true;
}

std::uint64_t Wakeup::sequence() {
  std::lock_guard<std::mutex> lock(m_);
  return seq_;
}

Participant::Participant(int domain_id, const std::string& dds_file) : domain_(domain_id) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(kParticipantProfile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("--dds " + dds_file + ": no participant profile '" + kParticipantProfile + "'");
  // Never Fast DDS's built-in transports (UDP on every interface, multicast discovery).
  if (qos.transport().use_builtin_transports || qos.transport().user_transports.empty())
    throw DdsError("--dds " + dds_file + ": participant profile '" + kParticipantProfile +
                   "' must set useBuiltinTransports false and list its userTransports");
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

SignalWatcher::SignalWatcher(Wakeup& wakeup, bool watch_children) : wakeup_(wakeup) {
  sigemptyset(&set_);
  sigaddset(&set_, SIGINT);
  sigaddset(&set_, SIGTERM);
  if (watch_children) sigaddset(&set_, SIGCHLD);
  pthread_sigmask(SIG_BLOCK, &set_, nullptr);
  thread_ = std::thread([this] {
    const timespec tick{0, 100'000'000};
    while (!quit_.load()) {
      const int sig = sigtimedwait(&set_, nullptr, &tick);
      if (sig == SIGCHLD) {
        child_event_ = true;
        wakeup_.notify();
      } else if (sig == SIGINT || sig == SIGTERM) {
        int expected = 0;
        stop_signal_.compare_exchange_strong(expected, sig);
        wakeup_.notify();
      }
    }
  });
}

SignalWatcher::~SignalWatcher() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
}

void SignalWatcher::resetInChild() {
  sigset_t all;
  sigemptyset(&all);
  pthread_sigmask(SIG_SETMASK, &all, nullptr);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::signal(SIGCHLD, SIG_DFL);
  std::signal(SIGPIPE, SIG_DFL);
}

std::string handleText(const fdds::InstanceHandle_t& h) {
  std::ostringstream os;
  os << h;
  return os.str();
}

}  // namespace skein::dds
