#pragma once
// What the main thread of a DDS program sleeps on, and how other threads wake it.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>

namespace skein::dds {

// The main thread sleeps on this; listeners, the signal thread and child watchers wake it.
//
// Inline work (lockstep's hot path): waking the main thread from Fast DDS's receive thread costs
// a thread switch per sample, so a reader listener may do the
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

}  // namespace skein::dds
