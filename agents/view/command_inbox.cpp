// SPDX-License-Identifier: Apache-2.0
#include "command_inbox.hpp"

#include <utility>

namespace shoal::view {

CommandInbox::Pushed CommandInbox::Push(Command command) {
  const auto* publish = std::get_if<PublishCommand>(&command);
  const std::size_t bytes = publish != nullptr && publish->payload ? publish->payload->size() : 0;
  const std::lock_guard lock(mu_);
  // An empty inbox takes any message, however large.
  if (publish != nullptr && !commands_.empty() && bytes_ + bytes > max_bytes_) {
    return {false, false};
  }
  commands_.push_back(std::move(command));
  bytes_ += bytes;
  const bool wake = asleep_;
  asleep_ = false;
  return {true, wake};
}

void CommandInbox::Take(std::vector<Command>& out) {
  out.clear();
  const std::lock_guard lock(mu_);
  std::swap(out, commands_);  // commands_ gets out's emptied storage back
  bytes_ = 0;
}

bool CommandInbox::Sleep() {
  const std::lock_guard lock(mu_);
  if (!commands_.empty()) return false;
  asleep_ = true;
  return true;
}

}  // namespace shoal::view
