// SPDX-License-Identifier: Apache-2.0
#include "outgoing_queue.hpp"

#include <utility>

namespace shoal::view {

OutgoingFrame TextFrame(std::string json) {
  OutgoingFrame f;
  f.payload = std::make_shared<const std::string>(std::move(json));
  return f;
}

OutgoingFrame MessageDataFrame(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                               std::shared_ptr<const std::string> payload) {
  OutgoingFrame f;
  f.binary = true;
  f.droppable = true;
  f.header = EncodeMessageDataHeader(subscription_id, log_time_ns);
  f.header_size = kMessageDataHeaderSize;
  f.payload = std::move(payload);
  return f;
}

bool OutgoingQueue::Push(OutgoingFrame frame) {
  const std::size_t size = frame.size();
  if (frame.droppable && !frames_.empty() &&
      (bytes_ + size > budget_.bytes || frames_.size() + 1 > budget_.frames)) {
    ++dropped_;
    return false;
  }
  bytes_ += size;
  frames_.push_back(std::move(frame));
  return true;
}

void OutgoingQueue::Pop() {
  bytes_ -= frames_.front().size();
  if (frames_.front().droppable) ++sent_;
  frames_.pop_front();
}

void OutgoingQueue::Clear() noexcept {
  frames_.clear();
  bytes_ = 0;
}

}  // namespace shoal::view
