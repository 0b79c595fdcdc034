// SPDX-License-Identifier: Apache-2.0
#pragma once
// The shell of shoal-view: a read-only observer of the domain (or a player
// of a recorded run.mcap) serving the Foxglove WebSocket protocol and the
// built-in page on one port.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "dds/shoal_dds.hpp"
#include "foxglove_server.hpp"
#include "foxglove_sink.hpp"
#include "record/run_observer.hpp"

namespace shoal::view {

class Replay;

struct ViewOptions {
  std::string address = "127.0.0.1";
  std::uint16_t port = 8765;
  std::string replay;        ///< run.mcap to play; empty: live
  double speed = 1.0;        ///< replay: run seconds per wall second
  bool exit_at_end = false;  ///< replay: exit when the file is played
  int every_steps = 10;      ///< live: a view frame every that many steps
  dds_domainid_t domain = 0;
  dds_duration_t liveliness_lease = dds::kDefaultLivelinessLease;
  std::optional<dds::SecurityFiles> security;
};

class ViewNode {
 public:
  /// Opens the replay file (throws mcap::McapError naming the offset) or
  /// joins the domain (throws dds::Error), then listens (throws
  /// std::runtime_error naming the address and port).
  explicit ViewNode(const ViewOptions& options);
  ~ViewNode();
  ViewNode(const ViewNode&) = delete;
  ViewNode& operator=(const ViewNode&) = delete;

  /// Serves until Wake() (130) or, with exit_at_end, the replay's end (0);
  /// 1 when a replay file turns out corrupt while playing.
  int Run();
  void Wake();

 private:
  ViewOptions opt_;
  std::unique_ptr<Replay> replay_;  // replay mode
  std::unique_ptr<FoxgloveServer> server_;
  std::unique_ptr<dds::Participant> participant_;  // live mode
  std::unique_ptr<FoxgloveSink> sink_;
  std::unique_ptr<record::RunObserver> observer_;
  bool stop_ = false, ended_ = false;  // under mutex_
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace shoal::view
