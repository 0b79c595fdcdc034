// SPDX-License-Identifier: Apache-2.0
#pragma once
// The Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1, spec:
// github foxglove/ws-protocol, docs/spec.md), the part shoal-view speaks:
// the server sends serverInfo, advertise, unadvertise, status and binary
// messageData; a client may only subscribe and unsubscribe (the server
// declares no capability: no client publishing, parameters or services).
// Anything else a client sends is a protocol violation that closes its
// connection (and only its own).
//
// Pure: the messages as text and bytes, and one client's subscriptions; the
// sockets are foxglove_server.cpp's.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace shoal::view {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";

/// One channel as the server advertises it (the schema is text: IDL or a
/// JSON schema). A latched channel's last message is sent to every client
/// that subscribes to it later (the static scene).
struct ChannelSpec {
  std::string topic;
  std::string encoding;         // message encoding: "cdr", "json"
  std::string schema_name;      // "shoal::GroundTruth", "shoal.ViewFrame"
  std::string schema;           // the schema's text
  std::string schema_encoding;  // "omgidl", "jsonschema"
  bool latched = false;
};

struct Channel {
  std::uint32_t id = 0;
  ChannelSpec spec;
};

// WebSocket close codes (RFC 6455, 7.4.1).
inline constexpr std::uint16_t kCloseGoingAway = 1001;
inline constexpr std::uint16_t kCloseProtocolError = 1002;
inline constexpr std::uint16_t kCloseUnsupportedData = 1003;
/// A close frame's reason holds at most 123 bytes (125 less the code).
inline constexpr std::size_t kMaxCloseReason = 123;

// What a client may send.
struct Subscription {
  std::uint32_t id = 0;  // chosen by the client
  std::uint32_t channel_id = 0;
};
struct SubscribeOp {
  std::vector<Subscription> subscriptions;
};
struct UnsubscribeOp {
  std::vector<std::uint32_t> subscription_ids;
};
/// Why the connection is closed: the close code and a reason of at most
/// kMaxCloseReason ASCII bytes.
struct ProtocolViolation {
  std::uint16_t close_code = kCloseProtocolError;
  std::string reason;
};
using ClientOp = std::variant<SubscribeOp, UnsubscribeOp, ProtocolViolation>;

/// Parses one text frame from a client. Not JSON, not an object, no string
/// `op`, an unknown op or a field of the wrong type: 1002 (protocol error);
/// an op of the spec this server does not support (its capabilities are
/// empty): 1003 (unsupported data).
ClientOp ParseClientText(std::string_view text);
/// A binary frame from a client (client publishing is not supported): 1003.
ProtocolViolation BinaryFrameViolation();

/// Whether a Sec-WebSocket-Protocol header (a comma-separated list) offers
/// kSubprotocol.
bool OffersSubprotocol(std::string_view header);

// What the server sends. JSON text; strings that are not UTF-8 have their
// bad bytes replaced (never throws on content).
enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };
std::string ServerInfoJson(std::string_view name, std::string_view session_id);
std::string AdvertiseJson(std::span<const Channel> channels);
std::string UnadvertiseJson(std::span<const std::uint32_t> channel_ids);
std::string StatusJson(StatusLevel level, std::string_view message);

/// The head of a binary messageData frame: opcode 0x01, subscription id
/// (uint32 LE), log time (uint64 LE, ns); the payload follows it.
inline constexpr std::byte kOpMessageData{0x01};
inline constexpr std::size_t kMessageDataHeaderSize = 1 + 4 + 8;
using MessageDataHeader = std::array<std::byte, kMessageDataHeaderSize>;
MessageDataHeader EncodeMessageDataHeader(std::uint32_t subscription_id,
                                          std::uint64_t log_time_ns) noexcept;

/// One client's subscriptions: at most one per channel, ids unique among the
/// active ones (an id is free again once unsubscribed).
class ClientSubscriptions {
 public:
  /// Adds `s`; returns why it was refused (for an error status), the
  /// subscriptions unchanged, when the channel is unknown (`channel_known`
  /// false), the id is in use or the channel is already subscribed.
  std::optional<std::string> Add(const Subscription& s, bool channel_known);
  /// Removes a subscription; returns why not when the id is not active.
  std::optional<std::string> Remove(std::uint32_t subscription_id);
  /// The channel is gone (unadvertised): its subscription with it.
  void DropChannel(std::uint32_t channel_id);
  /// The subscription id for `channel_id`, if subscribed.
  std::optional<std::uint32_t> Of(std::uint32_t channel_id) const;
  std::size_t size() const noexcept { return channel_of_.size(); }

 private:
  std::map<std::uint32_t, std::uint32_t> channel_of_;       // subscription id -> channel id
  std::map<std::uint32_t, std::uint32_t> subscription_of_;  // channel id -> subscription id
};

}  // namespace shoal::view
