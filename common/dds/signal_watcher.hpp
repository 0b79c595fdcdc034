// SPDX-License-Identifier: Apache-2.0
#pragma once
// Ctrl-C / SIGTERM handling for DDS processes.
//
// A signal handler may not call dds_set_guardcondition (it takes a lock), so
// the signals are blocked and a watcher thread receives them with
// sigtimedwait() and runs the callback as ordinary code, typically
//   dds::SignalWatcher signals([&](int) { stop = true; waitset.Wake(); });

#include <atomic>
#include <csignal>
#include <functional>
#include <initializer_list>
#include <thread>

namespace shoal::dds {

class SignalWatcher {
 public:
  /// Blocks `signals` in the calling thread, so in every thread it creates
  /// afterwards, and calls on_signal(signo) on the watcher thread each time
  /// one arrives. Construct it first in main(), before any Participant:
  /// threads created earlier (Cyclone's own) would keep the signals unblocked
  /// and take their default action (terminate). Throws std::system_error.
  explicit SignalWatcher(std::function<void(int)> on_signal,
                         std::initializer_list<int> signals = {SIGINT, SIGTERM});
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;
  /// Stops the watcher (within 100 ms) and restores the signal mask.
  ~SignalWatcher();

  /// The last signal received, 0 if none.
  int last_signal() const noexcept { return last_signal_.load(); }

 private:
  void Run();

  std::function<void(int)> on_signal_;
  sigset_t set_{};
  sigset_t old_mask_{};
  std::atomic<bool> stop_{false};
  std::atomic<int> last_signal_{0};
  std::thread thread_;
};

}  // namespace shoal::dds
