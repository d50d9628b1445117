#pragma once
// Signals of a DDS program, delivered to the main thread through its Wakeup.
#include <atomic>
#include <csignal>
#include <thread>

#include "skein/dds/wakeup.hpp"

namespace skein::dds {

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

}  // namespace skein::dds
