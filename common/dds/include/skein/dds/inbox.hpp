#pragma once
// Endpoint listeners: reader inboxes that hand samples and liveliness changes to the main
// thread (Wakeup), and the matched-endpoint bookkeeping of readers and writers.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <set>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "skein/dds/wakeup.hpp"

namespace skein::dds {

namespace fdds = eprosima::fastdds::dds;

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
    if (muted_) {  // taken and dropped, nobody woken
      T sample;
      fdds::SampleInfo info;
      while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      }
      return;
    }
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
    if (muted_) return;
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

  // From now on samples and liveliness changes are dropped as they come (a reader no longer
  // needed costs no wake-up; deleting it could wait for a listener that waits for the work lock).
  void mute() { muted_ = true; }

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
  std::atomic<bool> muted_{false};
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

}  // namespace skein::dds
