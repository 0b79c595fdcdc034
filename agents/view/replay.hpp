// SPDX-License-Identifier: Apache-2.0
#pragma once
// Replay: a recorded run.mcap played to shoal-view's clients on the run
// clock scaled by a speed, with play, pause, speed and restart from the
// page (GET /api/replay).
//
// The file is read through once when it opens: a truncated or corrupt file
// is refused then, with the offset (mcap::McapError), before anyone
// connects. Playing then streams it from the start again, one chunk in
// memory at a time.

#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "foxglove_server.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/player.hpp"

namespace shoal::view {

class Replay {
 public:
  /// Reads `path` through (throws mcap::McapError naming the offset).
  Replay(const std::string& path, double speed);
  ~Replay();
  Replay(const Replay&) = delete;
  Replay& operator=(const Replay&) = delete;

  /// Advertises the file's channels on `server` and starts playing.
  void Start(FoxgloveServer& server);
  /// The /api/replay endpoint: "?play=0|1&speed=X&restart=1" changes the
  /// playback, then its state as JSON. Throws std::invalid_argument for a
  /// bad query (the server answers 400).
  std::optional<std::string> Api(std::string_view target);
  /// Blocks until the file has been played to its end, or Stop().
  void WaitEnd();
  void Stop();
  /// Why playing failed ("" when it did not).
  std::string error() const;

  std::uint64_t messages() const noexcept { return messages_; }

 private:
  void Loop();
  bool Fetch();  // the next message into pending_; false at the end
  std::string StateJson(mcap::Player::TimePoint now) const;

  std::string path_;
  std::uint64_t messages_ = 0;
  std::map<std::uint16_t, ChannelSpec> specs_;  // the file's channels
  mcap::Player player_;
  FoxgloveServer* server_ = nullptr;
  std::map<std::uint16_t, std::uint32_t> channel_of_;  // file channel -> server channel
  std::unique_ptr<mcap::Reader> reader_;

  struct Pending {
    std::uint16_t channel = 0;
    std::uint64_t log_time = 0;
    std::vector<std::byte> data;
  };
  std::optional<Pending> pending_;
  bool at_end_ = false;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool stop_ = false, restart_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace shoal::view
