// SPDX-License-Identifier: Apache-2.0
#include "dds/signal_watcher.hpp"

#include <pthread.h>

#include <cerrno>
#include <ctime>
#include <system_error>

namespace shoal::dds {

SignalWatcher::SignalWatcher(std::function<void(int)> on_signal, std::initializer_list<int> signals)
    : on_signal_(std::move(on_signal)) {
  sigemptyset(&set_);
  for (int s : signals) sigaddset(&set_, s);
  if (const int rc = pthread_sigmask(SIG_BLOCK, &set_, &old_mask_); rc != 0) {
    throw std::system_error(rc, std::generic_category(), "pthread_sigmask");
  }
  thread_ = std::thread([this] { Run(); });
}

SignalWatcher::~SignalWatcher() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  (void)pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
}

void SignalWatcher::Run() {
  const timespec poll{0, 100'000'000};  // 100 ms: how quickly the destructor is noticed
  while (!stop_) {
    const int signo = sigtimedwait(&set_, nullptr, &poll);
    if (signo > 0) {
      last_signal_ = signo;
      if (on_signal_) on_signal_(signo);
    }
  }
}

}  // namespace shoal::dds
