#include "skein/dds/signals.hpp"

#include <pthread.h>

namespace skein::dds {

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

}  // namespace skein::dds
