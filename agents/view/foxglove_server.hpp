// SPDX-License-Identifier: Apache-2.0
#pragma once
// shoal-view's server: the Foxglove WebSocket protocol (foxglove_protocol.hpp)
// and the page over plain HTTP (http_route.hpp), on one port.
//
// One I/O thread, owned by the server, does all the socket work and owns
// the server's state (server_state.hpp). Advertise, Unadvertise and Publish
// may be called from any thread and never wait for a client or for the I/O
// thread: they copy the payload, push it onto a short-locked inbox
// (command_inbox.hpp) and wake the I/O thread once per batch. Each client
// has its own bounded queue (outgoing_queue.hpp); a client that reads too
// slowly, or not at all, loses message data (counted per client and in
// dropped()) and holds up nobody. The caller is the DDS loop of a lockstep
// run, which must never slow down.
//
// Boost.Beast stays inside foxglove_server.cpp (it compiles slowly).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "foxglove_protocol.hpp"
#include "http_route.hpp"
#include "outgoing_queue.hpp"
#include "server_state.hpp"

namespace shoal::view {
namespace detail {
class ServerCore;
}

struct ServerOptions {
  QueueBudget client_queue;  // per client
};

class FoxgloveServer {
 public:
  /// Binds address:port (port 0: any free port) and starts serving. Throws
  /// std::runtime_error "cannot listen on 127.0.0.1:8765: Address already in
  /// use" (or the address's fault). `page`: the files served over HTTP.
  FoxgloveServer(const std::string& address, std::uint16_t port, std::string server_name, Page page,
                 ServerOptions options = {});
  /// Stops the I/O thread: clients get a close frame (1001) when they can
  /// take it, and are cut off after a short grace period otherwise.
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// The bound port.
  std::uint16_t port() const noexcept;

  /// Adds a channel (ids from 1, never reused); advertised to every client
  /// now and to each one that connects later. Thread-safe.
  std::uint32_t Advertise(const ChannelSpec& spec);
  /// Removes a channel: clients are told, their subscriptions to it end.
  /// Unknown ids are ignored. Thread-safe.
  void Unadvertise(std::uint32_t channel);
  /// Queues the message for every client subscribed to `channel` (a latched
  /// channel also keeps it for later subscribers). Thread-safe, never
  /// blocks on a client, never throws but std::bad_alloc; unknown channels
  /// are ignored.
  void Publish(std::uint32_t channel, std::uint64_t log_time_ns,
               std::span<const std::byte> payload);

  /// The endpoints under /api/ (none by default). Thread-safe; may be set
  /// at any time.
  void SetApiHandler(ApiHandler handler);

  /// Message data frames lost to slow clients (and to an I/O thread
  /// starved so long that 64 MiB of messages waited for it), over the
  /// server's life. Thread-safe; as of the last batch the I/O thread took.
  std::uint64_t dropped() const noexcept;
  /// The clients connected now. Asks the I/O thread and waits for its
  /// answer (not for any client): not for the publishing loop.
  std::vector<ClientStats> clients() const;

 private:
  std::unique_ptr<detail::ServerCore> core_;
};

}  // namespace shoal::view
