// SPDX-License-Identifier: Apache-2.0
#include "server_state.hpp"

#include <utility>
#include <variant>

namespace shoal::view {

ServerState::ServerState(std::string server_name, std::string session_id, QueueBudget budget)
    : name_(std::move(server_name)), session_id_(std::move(session_id)), budget_(budget) {}

void ServerState::Queue(Client& c, OutgoingFrame frame) {
  if (!c.queue.Push(std::move(frame))) ++dropped_;
}

void ServerState::Advertise(std::uint32_t id, ChannelSpec spec) {
  const Channel channel{id, std::move(spec)};
  const std::string text = AdvertiseJson(std::span(&channel, 1));
  channels_.insert_or_assign(id, ChannelState{channel.spec, nullptr, 0});
  for (auto& [client, c] : clients_) Queue(c, TextFrame(text));
}

void ServerState::Unadvertise(std::uint32_t id) {
  if (channels_.erase(id) == 0) return;
  const std::string text = UnadvertiseJson(std::span(&id, 1));
  for (auto& [client, c] : clients_) {
    c.subscriptions.DropChannel(id);
    Queue(c, TextFrame(text));
  }
}

void ServerState::Publish(std::uint32_t channel, std::uint64_t log_time_ns,
                          const std::shared_ptr<const std::string>& payload) {
  const auto it = channels_.find(channel);
  if (it == channels_.end()) return;
  if (it->second.spec.latched) {
    it->second.latched = payload;
    it->second.latched_time_ns = log_time_ns;
  }
  for (auto& [client, c] : clients_) {
    if (const auto sub = c.subscriptions.Of(channel)) {
      Queue(c, MessageDataFrame(*sub, log_time_ns, payload));
    }
  }
}

void ServerState::Connect(std::uint64_t id, std::string remote) {
  Client& c = clients_.insert_or_assign(id, Client{std::move(remote), {}, OutgoingQueue(budget_)})
                  .first->second;
  Queue(c, TextFrame(ServerInfoJson(name_, session_id_)));
  std::vector<Channel> all;
  all.reserve(channels_.size());
  for (const auto& [channel, s] : channels_) all.push_back({channel, s.spec});
  Queue(c, TextFrame(AdvertiseJson(all)));  // even when empty: every client gets one
}

void ServerState::Disconnect(std::uint64_t id) { clients_.erase(id); }

std::optional<ProtocolViolation> ServerState::Receive(std::uint64_t id, bool binary,
                                                      std::string_view data) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return std::nullopt;
  if (binary) return BinaryFrameViolation();
  ClientOp op = ParseClientText(data);
  if (auto* v = std::get_if<ProtocolViolation>(&op)) return std::move(*v);
  if (const auto* s = std::get_if<SubscribeOp>(&op)) Subscribe(it->second, *s);
  if (const auto* u = std::get_if<UnsubscribeOp>(&op)) Unsubscribe(it->second, *u);
  return std::nullopt;
}

void ServerState::Subscribe(Client& c, const SubscribeOp& op) {
  for (const Subscription& sub : op.subscriptions) {
    const auto channel = channels_.find(sub.channel_id);
    if (auto refused = c.subscriptions.Add(sub, channel != channels_.end())) {
      Queue(c, TextFrame(StatusJson(StatusLevel::kError, *refused)));
      continue;
    }
    const ChannelState& s = channel->second;
    if (s.latched) Queue(c, MessageDataFrame(sub.id, s.latched_time_ns, s.latched));
  }
}

void ServerState::Unsubscribe(Client& c, const UnsubscribeOp& op) {
  for (const std::uint32_t id : op.subscription_ids) {
    if (auto refused = c.subscriptions.Remove(id)) {
      Queue(c, TextFrame(StatusJson(StatusLevel::kWarning, *refused)));
    }
  }
}

OutgoingQueue* ServerState::queue(std::uint64_t id) {
  const auto it = clients_.find(id);
  return it == clients_.end() ? nullptr : &it->second.queue;
}

std::vector<ClientStats> ServerState::clients() const {
  std::vector<ClientStats> out;
  out.reserve(clients_.size());
  for (const auto& [id, c] : clients_) {
    out.push_back({id, c.remote, c.subscriptions.size(), c.queue.size(), c.queue.bytes(),
                   c.queue.sent(), c.queue.dropped()});
  }
  return out;
}

}  // namespace shoal::view
