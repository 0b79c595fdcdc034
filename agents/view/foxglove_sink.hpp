// SPDX-License-Identifier: Apache-2.0
#pragma once
// FoxgloveSink: an observed run published to shoal-view's clients.
//
// Every topic and drone becomes a channel advertised on first sight (cdr
// with its omgidl schema, the same channels as run.mcap), and the view's
// JSON channels are advertised at once; the scene is latched so a page that
// opens mid-run draws it. Publishing never blocks (the server drops frames
// for slow clients).

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "foxglove_server.hpp"
#include "record/run_observer.hpp"

namespace shoal::view {

class FoxgloveSink : public record::ObserverSink {
 public:
  explicit FoxgloveSink(FoxgloveServer& server);

  void OnRun(std::uint64_t run_id, const Scenario& scenario, const ViewModel& model) override;
  void OnSample(const dds::TapSample& s, std::uint64_t log_time_ns) override;
  void OnView(const ViewMessage& m) override;

  std::uint64_t published() const noexcept { return published_; }

 private:
  FoxgloveServer& server_;
  std::map<std::pair<const void*, std::int32_t>, std::uint32_t> cdr_;  // (topic, drone) -> channel
  std::map<ViewChannel, std::uint32_t> view_;
  std::uint64_t published_ = 0;
};

}  // namespace shoal::view
