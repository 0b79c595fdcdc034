// SPDX-License-Identifier: Apache-2.0
#pragma once
// One client's outgoing frames, bounded so that a client that reads slowly
// or not at all costs a bounded amount of memory and never holds up the
// publisher: message data beyond the budget is dropped (and counted), not
// waited for. Control messages (serverInfo, advertise, unadvertise, status)
// always queue: they are few and small, and a client that lost one would
// misread everything after it.
//
// Pure, one thread: the server's I/O thread pushes, and writes the front
// frame, popping it once written (the frame in flight still counts against
// the budget).

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "foxglove_protocol.hpp"

namespace shoal::view {

struct QueueBudget {
  std::size_t bytes = std::size_t{4} << 20;  // queued bytes (headers and payloads)
  std::size_t frames = 4096;                 // queued frames
};

/// One WebSocket message: text (JSON) or binary (a messageData header and
/// its payload). The payload is shared by every client it goes to.
struct OutgoingFrame {
  bool binary = false;
  bool droppable = false;  // message data
  MessageDataHeader header{};
  std::size_t header_size = 0;  // 0 for text, kMessageDataHeaderSize for messageData
  std::shared_ptr<const std::string> payload;

  std::size_t size() const noexcept { return header_size + (payload ? payload->size() : 0); }
};

/// A text frame of `json`.
OutgoingFrame TextFrame(std::string json);
/// A messageData frame for `subscription_id`.
OutgoingFrame MessageDataFrame(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                               std::shared_ptr<const std::string> payload);

class OutgoingQueue {
 public:
  explicit OutgoingQueue(QueueBudget budget = {}) : budget_(budget) {}

  /// Queues `frame`. A droppable frame is dropped instead (returns false,
  /// counted) when the queue is not empty and would go over either budget
  /// with it; into an empty queue it always goes (a frame larger than the
  /// whole budget is still sent, alone).
  bool Push(OutgoingFrame frame);
  bool empty() const noexcept { return frames_.empty(); }
  /// The oldest frame (the one being written); the queue must not be empty.
  const OutgoingFrame& front() const { return frames_.front(); }
  /// The front frame was written (counted in sent() if message data).
  void Pop();
  /// Forgets every queued frame (a client being closed).
  void Clear() noexcept;

  std::size_t bytes() const noexcept { return bytes_; }
  std::size_t size() const noexcept { return frames_.size(); }
  std::uint64_t dropped() const noexcept { return dropped_; }
  /// Message data frames written (popped).
  std::uint64_t sent() const noexcept { return sent_; }

 private:
  QueueBudget budget_;
  std::deque<OutgoingFrame> frames_;
  std::size_t bytes_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t sent_ = 0;
};

}  // namespace shoal::view
