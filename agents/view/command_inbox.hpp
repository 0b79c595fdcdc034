// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the callers of FoxgloveServer hand to its I/O thread: channels
// advertised and removed, messages published. Callers push (any thread, a
// short lock, never a wait on the consumer); the I/O thread takes
// everything queued so far in one go, polling while messages flow, and
// goes to sleep once they stop. Only the push that finds it asleep must
// wake it: a wake-up is a system call, and the woken thread, with the
// sockets' work to do, may take the caller's core (measured: a wake per
// message made Publish take 50-300 us on a busy 2-core machine, where a
// push alone takes about 2).
//
// Bounded: published messages beyond `max_bytes` of payload waiting for the
// I/O thread (a thread starved of CPU) are refused, to be counted as
// dropped. Channel changes are never refused.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "foxglove_protocol.hpp"

namespace shoal::view {

struct AdvertiseCommand {
  std::uint32_t channel = 0;
  ChannelSpec spec;
};
struct UnadvertiseCommand {
  std::uint32_t channel = 0;
};
struct PublishCommand {
  std::uint32_t channel = 0;
  std::uint64_t log_time_ns = 0;
  std::shared_ptr<const std::string> payload;
};
using Command = std::variant<AdvertiseCommand, UnadvertiseCommand, PublishCommand>;

class CommandInbox {
 public:
  static constexpr std::size_t kDefaultMaxBytes = std::size_t{64} << 20;

  explicit CommandInbox(std::size_t max_bytes = kDefaultMaxBytes) : max_bytes_(max_bytes) {}

  struct Pushed {
    bool accepted = true;  // false: a publish refused, the inbox being full
    bool wake = false;     // the consumer was asleep: wake it (it is awake now)
  };
  /// Thread-safe.
  Pushed Push(Command command);
  /// The consumer: every command pushed so far, in order, into `out`
  /// (cleared first; its capacity is kept for the next batch).
  void Take(std::vector<Command>& out);
  /// The consumer would stop polling: true, and asleep until a push wakes
  /// it, when nothing is waiting; false (take again) otherwise.
  bool Sleep();

 private:
  const std::size_t max_bytes_;
  std::mutex mu_;
  std::vector<Command> commands_;  // mu_
  std::size_t bytes_ = 0;          // mu_: payload bytes in commands_
  bool asleep_ = true;             // mu_: the consumer waits for a wake-up
};

}  // namespace shoal::view
