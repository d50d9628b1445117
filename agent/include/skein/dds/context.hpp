#pragma once
// The DDS glue shared by skein-agent and skein-ground: profile files, the participant (always
// from the "skein_participant" profile, never Fast DDS's built-in transports), topics and
// endpoints from the QoS profiles, listener inboxes that hand samples to the main thread, the
// delay model read from the --qos file, signals, and default file paths.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "skein/neighbour.hpp"

namespace skein::dds {

namespace fdds = eprosima::fastdds::dds;

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Loads a Fast DDS XML profile file. `option` names where it came from in errors ("--dds").
// Throws DdsError naming the file when it is missing or Fast DDS rejects it.
void loadProfileFile(const std::string& path, const std::string& option);

// The endpoint profiles every communication model shares: endpoints.xml beside `qos_file` (so a
// folder of models carries its own), else deploy/qos/endpoints.xml (findDeployFile).
std::string endpointsFileFor(const std::string& qos_file);
// Loads endpointsFileFor(qos_file) and then the communication model `qos_file` (--qos), each once.
void loadQosFiles(const std::string& qos_file);
// Checks that the loaded files define every writer/reader profile Skein uses and the model.
void checkQosProfiles(const std::string& qos_file);

// The emulated communication model from the skein.delay.* properties (topics.hpp). `source`
// names the file in errors. min_steps and max_steps are required, drop_probability (0) and seed
// (1) optional; integers 0 <= min <= max <= 20, drop_probability in [0, 1].
DelayModelParams delayModelFromProperties(const eprosima::fastrtps::rtps::PropertyPolicy& props,
                                          const std::string& source);
// Loads the QoS files (once) and reads the delay_model profile of `qos_file`, after checking
// that the shared plan_reader profile is RELIABLE with a KEEP_LAST depth of at least
// max_steps + 2. Every program reads the model this way, so they cannot disagree.
DelayModelParams delayModelFromQosFile(const std::string& qos_file);
// "paper_delay" for ".../paper_delay.xml": the summary's qos_profile.
std::string profileName(const std::string& qos_file);

// deploy/<relative> of the executable's repository (<exe dir>/../../deploy, the build tree
// layout build/bin/), else of the current directory. Throws DdsError saying where it looked.
std::string findDeployFile(const std::string& relative);
std::filesystem::path executableDir();
// This machine's name (gethostname), "?" when it has none: the AgentStatus host, mission ids.
std::string hostName();

// The main thread sleeps on this; listeners, the signal thread and child watchers wake it.
//
// Inline work (lockstep's hot path): waking the main thread from Fast DDS's receive thread costs
// a thread switch per sample (~0.3 ms on a loaded 2-core VM), so a reader listener may do the
// main thread's work itself. The work lock makes that safe: the main thread holds it (holdWork)
// except while it sleeps in waitUntil, and a listener only try-locks it, runs the inline handler
// and wakes the main thread only when the handler says so. A listener never blocks on the work
// lock, so it cannot deadlock with Fast DDS's own locks; when the lock is busy it just notifies.
class Wakeup {
 public:
  void notify();
  // From reader listeners (new data): runs the inline handler if the work lock is free, else
  // (or when the handler asks for it) wakes the main thread.
  void dataArrived();
  // The main thread takes the work lock for good (released only inside waitUntil).
  void holdWork();
  // Set / clear (nullptr) by the thread holding the work lock. The handler runs with the work
  // lock held; it returns true when the main thread must still look.
  void setInlineHandler(std::function<bool()> handler);
  // Returns when notified after `seen` or at the deadline; updates `seen`.
  template <typename Clock, typename Duration>
  void waitUntil(std::uint64_t& seen, const std::chrono::time_point<Clock, Duration>& deadline) {
    const bool held = releaseWork();
    {
      std::unique_lock<std::mutex> lock(m_);
      cv_.wait_until(lock, deadline, [&] { return seq_ != seen; });
      seen = seq_;
    }
    if (held) reacquireWork();
  }
  void waitFor(std::uint64_t& seen, std::chrono::nanoseconds d) {
    waitUntil(seen, std::chrono::steady_clock::now() + d);
  }
  std::uint64_t sequence();
  // Gives the work lock up (true when this thread held it); listeners then only notify.
  bool releaseWork();

 private:
  void reacquireWork();
  std::mutex m_;
  std::condition_variable cv_;
  std::uint64_t seq_ = 0;
  std::mutex work_;
  std::function<bool()> handler_;  // guarded by work_
};

struct LivelinessEvent {
  int alive_count = 0;
  int not_alive_count = 0;
  int alive_change = 0;
  int not_alive_change = 0;
  fdds::InstanceHandle_t publication;
};

// The endpoints an endpoint is matched with, from its listener's matched callbacks (Fast DDS 2.9
// does not implement get_matched_subscriptions/publications). A participant's own reader
// matches its own writer, so `remote` counts only endpoints of other participants.
class MatchTracker {
 public:
  void update(const fdds::InstanceHandle_t& h, int change) {
    std::lock_guard<std::mutex> lock(m_);
    if (change > 0) matched_.insert(h);
    if (change < 0) matched_.erase(h);
  }
  int remote(const eprosima::fastrtps::rtps::GUID_t& own) const {
    std::lock_guard<std::mutex> lock(m_);
    int n = 0;
    for (const auto& h : matched_)
      if (eprosima::fastrtps::rtps::iHandle2GUID(h).guidPrefix != own.guidPrefix) ++n;
    return n;
  }

 private:
  mutable std::mutex m_;
  std::set<fdds::InstanceHandle_t> matched_;
};

// A reader's listener: takes every valid sample in Fast DDS's thread and queues it, with the
// writer's handle, for the main thread.
template <typename T>
class Inbox : public fdds::DataReaderListener {
 public:
  struct Item {
    T sample;
    fdds::InstanceHandle_t publication;
    std::int64_t source_ns = 0;     // written (writer's clock: system_clock)
    std::int64_t reception_ns = 0;  // received by Fast DDS (system_clock)
    std::int64_t queued_ns = 0;     // handed to the main thread (system_clock)
  };
  explicit Inbox(Wakeup& wakeup) : wakeup_(wakeup) {}

  void on_data_available(fdds::DataReader* reader) override {
    {
      std::lock_guard<std::mutex> lock(m_);
      Item item;
      fdds::SampleInfo info;
      while (reader->take_next_sample(&item.sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        item.publication = info.publication_handle;
        item.source_ns = info.source_timestamp.to_ns();
        item.reception_ns = info.reception_timestamp.to_ns();
        item.queued_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
        items_.push_back(item);
      }
    }
    wakeup_.dataArrived();
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    {
      std::lock_guard<std::mutex> lock(m_);
      events_.push_back({s.alive_count, s.not_alive_count, s.alive_count_change,
                         s.not_alive_count_change, s.last_publication_handle});
    }
    wakeup_.notify();
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matches_.update(s.last_publication_handle, s.current_count_change);
    wakeup_.notify();
  }
  // Writers of other participants matched with `reader` (this inbox's reader).
  int remoteWriters(fdds::DataReader* reader) const {
    return reader ? matches_.remote(reader->guid()) : 0;
  }

  std::vector<Item> drain() {
    std::vector<Item> out;
    std::lock_guard<std::mutex> lock(m_);
    out.swap(items_);
    return out;
  }
  std::vector<LivelinessEvent> drainLiveliness() {
    std::vector<LivelinessEvent> out;
    std::lock_guard<std::mutex> lock(m_);
    out.swap(events_);
    return out;
  }

 private:
  Wakeup& wakeup_;
  MatchTracker matches_;
  std::mutex m_;
  std::vector<Item> items_;
  std::vector<LivelinessEvent> events_;
};

// A writer's listener (one per writer): tracks its matched readers, wakes the main thread.
class WriterListener : public fdds::DataWriterListener {
 public:
  explicit WriterListener(Wakeup& w) : wakeup_(w) {}
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matches_.update(s.last_subscription_handle, s.current_count_change);
    wakeup_.notify();
  }
  // Readers of other participants matched with `writer` (this listener's writer).
  int remoteReaders(fdds::DataWriter* writer) const {
    return writer ? matches_.remote(writer->guid()) : 0;
  }

 private:
  Wakeup& wakeup_;
  MatchTracker matches_;
};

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
    fdds::TypeSupport type(new PubSubType());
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

// SIGINT/SIGTERM (and SIGCHLD when asked) go to a thread of their own, which records them and
// wakes the main thread. Construct it first in main(), before any other thread exists.
class SignalWatcher {
 public:
  SignalWatcher(Wakeup& wakeup, bool watch_children);
  ~SignalWatcher();
  int stopSignal() const { return stop_signal_.load(); }  // 0 until SIGINT/SIGTERM
  bool takeChildEvent() { return child_event_.exchange(false); }
  // In a forked child before exec: restores the default signal mask.
  static void resetInChild();

 private:
  Wakeup& wakeup_;
  sigset_t set_;
  std::atomic<int> stop_signal_{0};
  std::atomic<bool> child_event_{false};
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

// Names a writer for logs: its GUID.
std::string handleText(const fdds::InstanceHandle_t& h);

}  // namespace skein::dds
