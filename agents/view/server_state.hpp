// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the Foxglove WebSocket server knows and decides, without sockets: the
// channels (with the last message of each latched one), the clients, each
// with its subscriptions and its bounded outgoing queue. A client is
// greeted with serverInfo and one advertise of every channel; channels
// added or removed later are advertised or unadvertised to every client;
// a published message goes, as messageData under the client's subscription
// id, to every client subscribed to its channel, and is dropped (counted)
// for one whose queue is full. A client's subscribe to an unknown channel,
// a reused subscription id or an unsubscribe of an id not in use gets a
// status message and the client is kept; anything malformed is a protocol
// violation for the caller to close the connection with.
//
// One thread only (the server's I/O thread); the writer of each connection
// takes the frames from its client's queue.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "foxglove_protocol.hpp"
#include "outgoing_queue.hpp"

namespace shoal::view {

/// One connected client, as the server reports it.
struct ClientStats {
  std::uint64_t id = 0;  // in order of connection, from 1
  std::string remote;    // "127.0.0.1:53412"
  std::size_t subscriptions = 0;
  std::size_t queued_frames = 0;
  std::size_t queued_bytes = 0;
  std::uint64_t sent = 0;     // message data frames written
  std::uint64_t dropped = 0;  // message data frames lost to a full queue
};

class ServerState {
 public:
  ServerState(std::string server_name, std::string session_id, QueueBudget budget);

  /// Adds channel `id` (not in use) and advertises it to every client.
  void Advertise(std::uint32_t id, ChannelSpec spec);
  /// Removes a channel (unknown ids are ignored): unadvertised to every
  /// client, its subscriptions ended.
  void Unadvertise(std::uint32_t id);
  /// Queues the message for every subscriber of `channel` (unknown channels
  /// are ignored); a latched channel keeps it for later subscribers.
  void Publish(std::uint32_t channel, std::uint64_t log_time_ns,
               const std::shared_ptr<const std::string>& payload);

  /// A client connected: queues serverInfo and the advertise of every
  /// channel. `id` must not be in use.
  void Connect(std::uint64_t id, std::string remote);
  /// The client is gone, or being closed: its queue and subscriptions too.
  void Disconnect(std::uint64_t id);
  /// A frame from client `id`: subscribe and unsubscribe are applied (with
  /// a status message for what is refused, the latched message for a new
  /// subscription); a malformed frame or a binary one is returned as the
  /// violation to close the connection with. Unknown clients are ignored.
  std::optional<ProtocolViolation> Receive(std::uint64_t id, bool binary, std::string_view data);

  /// Client `id`'s outgoing frames; nullptr for an unknown client.
  OutgoingQueue* queue(std::uint64_t id);
  /// Message data frames dropped for full queues, over the server's life.
  std::uint64_t dropped() const noexcept { return dropped_; }
  std::vector<ClientStats> clients() const;

 private:
  struct ChannelState {
    ChannelSpec spec;
    std::shared_ptr<const std::string> latched;  // the last message of a latched channel
    std::uint64_t latched_time_ns = 0;
  };
  struct Client {
    std::string remote;
    ClientSubscriptions subscriptions;
    OutgoingQueue queue;
  };

  void Queue(Client& c, OutgoingFrame frame);
  void Subscribe(Client& c, const SubscribeOp& op);
  void Unsubscribe(Client& c, const UnsubscribeOp& op);

  const std::string name_;
  const std::string session_id_;
  const QueueBudget budget_;
  std::map<std::uint32_t, ChannelState> channels_;
  std::map<std::uint64_t, Client> clients_;
  std::uint64_t dropped_ = 0;
};

}  // namespace shoal::view
