// SPDX-License-Identifier: Apache-2.0
#include "replay.hpp"

#include <spdlog/spdlog.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace shoal::view {
namespace {

using Clock = mcap::Player::Clock;

/// The run's first and last log time, its message count and channels (a
/// full read, which checks every chunk).
struct Span {
  std::uint64_t start = std::numeric_limits<std::uint64_t>::max(), end = 0, count = 0;
  std::map<std::uint16_t, ChannelSpec> channels;
};
Span ReadThrough(const std::string& path) {
  mcap::Reader reader(path);
  Span s;
  mcap::MessageView m;
  while (reader.Next(m)) {
    s.start = std::min(s.start, m.log_time);
    s.end = std::max(s.end, m.log_time);
    ++s.count;
  }
  if (s.count == 0) s.start = s.end = 0;
  for (const auto& [id, c] : reader.channels()) {
    ChannelSpec spec{c.topic, c.message_encoding, "", "", "", c.topic == "/shoal/view/scene"};
    const auto schema = reader.schemas().find(c.schema_id);
    if (schema != reader.schemas().end()) {
      spec.schema_name = schema->second.name;
      spec.schema = schema->second.data;
      spec.schema_encoding = schema->second.encoding;
    }
    s.channels.emplace(id, std::move(spec));
  }
  return s;
}

/// The value of `key` in a query "a=1&b=2", if present.
std::optional<std::string_view> Param(std::string_view query, std::string_view key) {
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    const std::size_t eq = item.find('=');
    if (item.substr(0, eq) == key)
      return eq == std::string_view::npos ? std::string_view() : item.substr(eq + 1);
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

}  // namespace

Replay::Replay(const std::string& path, double speed)
    : path_(path), player_([&] {
        Span s = ReadThrough(path);
        messages_ = s.count;
        specs_ = std::move(s.channels);
        return mcap::Player(s.start, s.end);
      }()) {
  player_.SetSpeed(speed, Clock::now());
  reader_ = std::make_unique<mcap::Reader>(path_);
}

Replay::~Replay() { Stop(); }

void Replay::Start(FoxgloveServer& server) {
  server_ = &server;
  // Every channel of the file at once: a client sees them all on connect.
  for (const auto& [id, spec] : specs_) channel_of_[id] = server.Advertise(spec);
  player_.Play(Clock::now());
  thread_ = std::thread([this] { Loop(); });
}

bool Replay::Fetch() {
  mcap::MessageView m;
  if (!reader_->Next(m)) return false;
  pending_ = Pending{m.channel_id, m.log_time, {m.data.begin(), m.data.end()}};
  return true;
}

void Replay::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (restart_) {
      restart_ = false;
      reader_ = std::make_unique<mcap::Reader>(path_);
      pending_.reset();
      at_end_ = false;
      player_.Seek(player_.start(), Clock::now());
    }
    try {
      if (!pending_ && !at_end_ && !Fetch()) {
        at_end_ = true;
        changed_.notify_all();
      }
    } catch (const std::exception& e) {
      error_ = e.what();
      spdlog::error("replay: {}", error_);
      at_end_ = true;
      changed_.notify_all();
    }
    if (at_end_) {
      changed_.wait(lock, [&] { return stop_ || restart_; });
      continue;
    }
    const auto now = Clock::now();
    if (player_.Due(pending_->log_time, now)) {
      const auto it = channel_of_.find(pending_->channel);
      if (it != channel_of_.end()) server_->Publish(it->second, pending_->log_time, pending_->data);
      pending_.reset();
      continue;
    }
    const auto due = player_.DueAt(pending_->log_time);
    if (due)
      changed_.wait_until(lock, *due);
    else
      changed_.wait(lock);  // paused: until a control
  }
}

std::string Replay::StateJson(mcap::Player::TimePoint now) const {
  const auto s = [](std::uint64_t ns) { return static_cast<double>(ns) * 1e-9; };
  return nlohmann::json{{"playing", player_.playing() && !at_end_},
                        {"speed", player_.speed()},
                        {"t", s(player_.RunTime(now))},
                        {"start", s(player_.start())},
                        {"end", s(player_.end())},
                        {"at_end", at_end_},
                        {"messages", messages_},
                        {"error", error_}}
      .dump();
}

std::optional<std::string> Replay::Api(std::string_view target) {
  constexpr std::string_view kPath = "/api/replay";
  if (target.substr(0, kPath.size()) != kPath) return std::nullopt;
  std::string_view rest = target.substr(kPath.size());
  if (!rest.empty() && rest[0] != '?') return std::nullopt;
  const std::string_view query = rest.empty() ? rest : rest.substr(1);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = Clock::now();
  if (const auto speed = Param(query, "speed")) {
    double v = 0;
    const auto [end, ec] = std::from_chars(speed->data(), speed->data() + speed->size(), v);
    if (ec != std::errc() || end != speed->data() + speed->size())
      throw std::invalid_argument("speed: not a number: '" + std::string(*speed) + "'");
    player_.SetSpeed(v, now);  // throws std::invalid_argument for <= 0 or non-finite
  }
  if (const auto play = Param(query, "play")) {
    if (*play == "1") {
      if (at_end_) restart_ = true;
      player_.Play(now);
    } else if (*play == "0") {
      player_.Pause(now);
    } else {
      throw std::invalid_argument("play: expected 0 or 1, not '" + std::string(*play) + "'");
    }
  }
  if (Param(query, "restart")) restart_ = true;
  changed_.notify_all();
  return StateJson(now);
}

void Replay::WaitEnd() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return stop_ || at_end_; });
}

void Replay::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::string Replay::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace shoal::view
