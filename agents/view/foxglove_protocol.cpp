// SPDX-License-Identifier: Apache-2.0
#include "foxglove_protocol.hpp"

#include <fmt/format.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

namespace shoal::view {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

/// The violation, its reason cut to what a close frame holds.
ProtocolViolation Violation(std::uint16_t code, std::string reason) {
  if (reason.size() > kMaxCloseReason) {
    reason.resize(kMaxCloseReason - 3);
    reason += "...";
  }
  return {code, std::move(reason)};
}

/// A client's value quoted for a close reason: JSON, ASCII only, short.
std::string Quoted(const json& value) {
  std::string s = value.dump(-1, ' ', true, json::error_handler_t::replace);
  constexpr std::size_t kMax = 40;
  if (s.size() > kMax) s = s.substr(0, kMax - 3) + "...";
  return s;
}

/// `object[key]` when it is an integer in [0, 2^32).
std::optional<std::uint32_t> U32(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_unsigned()) return std::nullopt;
  const auto v = it->get<std::uint64_t>();
  if (v > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
  return static_cast<std::uint32_t>(v);
}

ClientOp ParseSubscribe(const json& m) {
  const auto list = m.find("subscriptions");
  if (list == m.end() || !list->is_array()) {
    return Violation(kCloseProtocolError, "subscribe: \"subscriptions\" is not an array");
  }
  SubscribeOp op;
  op.subscriptions.reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& s = (*list)[i];
    if (!s.is_object()) {
      return Violation(kCloseProtocolError,
                       fmt::format("subscribe: subscriptions[{}] is not an object", i));
    }
    const auto id = U32(s, "id");
    const auto channel = U32(s, "channelId");
    if (!id || !channel) {
      return Violation(kCloseProtocolError,
                       fmt::format("subscribe: subscriptions[{}].{} is not a uint32", i,
                                   id ? "channelId" : "id"));
    }
    op.subscriptions.push_back({*id, *channel});
  }
  return op;
}

ClientOp ParseUnsubscribe(const json& m) {
  const auto list = m.find("subscriptionIds");
  if (list == m.end() || !list->is_array()) {
    return Violation(kCloseProtocolError, "unsubscribe: \"subscriptionIds\" is not an array");
  }
  UnsubscribeOp op;
  op.subscription_ids.reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& v = (*list)[i];
    if (!v.is_number_unsigned() ||
        v.get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max()) {
      return Violation(kCloseProtocolError,
                       fmt::format("unsubscribe: subscriptionIds[{}] is not a uint32", i));
    }
    op.subscription_ids.push_back(v.get<std::uint32_t>());
  }
  return op;
}

/// The client ops of the spec that need a capability this server does not
/// declare.
bool NeedsCapability(std::string_view op) {
  static constexpr std::array<std::string_view, 9> kOps = {"advertise",
                                                           "unadvertise",
                                                           "getParameters",
                                                           "setParameters",
                                                           "subscribeParameterUpdates",
                                                           "unsubscribeParameterUpdates",
                                                           "subscribeConnectionGraph",
                                                           "unsubscribeConnectionGraph",
                                                           "fetchAsset"};
  for (const auto k : kOps) {
    if (k == op) return true;
  }
  return false;
}

std::string Dump(const ordered_json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace

ClientOp ParseClientText(std::string_view text) {
  json m;
  try {
    m = json::parse(text);
  } catch (const json::parse_error& e) {
    return Violation(kCloseProtocolError,
                     fmt::format("text frame is not JSON (at byte {})", e.byte));
  }
  if (!m.is_object()) return Violation(kCloseProtocolError, "message is not a JSON object");
  const auto op = m.find("op");
  if (op == m.end() || !op->is_string()) {
    return Violation(kCloseProtocolError, "message has no string field \"op\"");
  }
  const auto& name = op->get_ref<const std::string&>();
  if (name == "subscribe") return ParseSubscribe(m);
  if (name == "unsubscribe") return ParseUnsubscribe(m);
  if (NeedsCapability(name)) {
    return Violation(kCloseUnsupportedData,
                     fmt::format("op {} is not supported (no capabilities)", Quoted(*op)));
  }
  return Violation(kCloseProtocolError, fmt::format("unknown op {}", Quoted(*op)));
}

ProtocolViolation BinaryFrameViolation() {
  return Violation(kCloseUnsupportedData,
                   "binary messages are not supported (no clientPublish capability)");
}

bool OffersSubprotocol(std::string_view header) {
  while (!header.empty()) {
    const auto comma = header.find(',');
    std::string_view token = header.substr(0, comma);
    header = comma == std::string_view::npos ? std::string_view{} : header.substr(comma + 1);
    const auto first = token.find_first_not_of(" \t");
    if (first == std::string_view::npos) continue;
    token = token.substr(first, token.find_last_not_of(" \t") - first + 1);
    if (token == kSubprotocol) return true;
  }
  return false;
}

std::string ServerInfoJson(std::string_view name, std::string_view session_id) {
  ordered_json j;
  j["op"] = "serverInfo";
  j["name"] = name;
  j["capabilities"] = ordered_json::array();
  j["supportedEncodings"] = ordered_json::array();
  j["metadata"] = ordered_json::object();
  j["sessionId"] = session_id;
  return Dump(j);
}

std::string AdvertiseJson(std::span<const Channel> channels) {
  ordered_json list = ordered_json::array();
  for (const Channel& c : channels) {
    ordered_json e;
    e["id"] = c.id;
    e["topic"] = c.spec.topic;
    e["encoding"] = c.spec.encoding;
    e["schemaName"] = c.spec.schema_name;
    e["schema"] = c.spec.schema;
    // Optional in the spec: without it a client derives it from the encoding.
    if (!c.spec.schema_encoding.empty()) e["schemaEncoding"] = c.spec.schema_encoding;
    list.push_back(std::move(e));
  }
  ordered_json j;
  j["op"] = "advertise";
  j["channels"] = std::move(list);
  return Dump(j);
}

std::string UnadvertiseJson(std::span<const std::uint32_t> channel_ids) {
  ordered_json j;
  j["op"] = "unadvertise";
  j["channelIds"] = ordered_json::array();
  for (const auto id : channel_ids) j["channelIds"].push_back(id);
  return Dump(j);
}

std::string StatusJson(StatusLevel level, std::string_view message) {
  ordered_json j;
  j["op"] = "status";
  j["level"] = static_cast<int>(level);
  j["message"] = message;
  return Dump(j);
}

MessageDataHeader EncodeMessageDataHeader(std::uint32_t subscription_id,
                                          std::uint64_t log_time_ns) noexcept {
  MessageDataHeader h{};
  h[0] = kOpMessageData;
  for (std::size_t i = 0; i < 4; ++i) {
    h[1 + i] = static_cast<std::byte>((subscription_id >> (8 * i)) & 0xffU);
  }
  for (std::size_t i = 0; i < 8; ++i) {
    h[5 + i] = static_cast<std::byte>((log_time_ns >> (8 * i)) & 0xffU);
  }
  return h;
}

std::optional<std::string> ClientSubscriptions::Add(const Subscription& s, bool channel_known) {
  if (!channel_known) {
    return fmt::format("subscription {}: unknown channel {}", s.id, s.channel_id);
  }
  if (channel_of_.count(s.id) != 0) {
    return fmt::format("subscription {}: id already in use (channel {})", s.id,
                       channel_of_.at(s.id));
  }
  if (const auto other = subscription_of_.find(s.channel_id); other != subscription_of_.end()) {
    return fmt::format("subscription {}: channel {} already subscribed as {}", s.id, s.channel_id,
                       other->second);
  }
  channel_of_.emplace(s.id, s.channel_id);
  subscription_of_.emplace(s.channel_id, s.id);
  return std::nullopt;
}

std::optional<std::string> ClientSubscriptions::Remove(std::uint32_t subscription_id) {
  const auto it = channel_of_.find(subscription_id);
  if (it == channel_of_.end()) {
    return fmt::format("unsubscribe: no subscription {}", subscription_id);
  }
  subscription_of_.erase(it->second);
  channel_of_.erase(it);
  return std::nullopt;
}

void ClientSubscriptions::DropChannel(std::uint32_t channel_id) {
  const auto it = subscription_of_.find(channel_id);
  if (it == subscription_of_.end()) return;
  channel_of_.erase(it->second);
  subscription_of_.erase(it);
}

std::optional<std::uint32_t> ClientSubscriptions::Of(std::uint32_t channel_id) const {
  const auto it = subscription_of_.find(channel_id);
  if (it == subscription_of_.end()) return std::nullopt;
  return it->second;
}

}  // namespace shoal::view
