#include "skein/dds/wakeup.hpp"

#include <utility>

namespace skein::dds {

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

}  // namespace skein::dds
