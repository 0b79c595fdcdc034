// SPDX-License-Identifier: Apache-2.0
#pragma once
// McapSink: a run observed into an MCAP file (run.mcap).
//
// One channel per topic and drone ("/shoal/drone/3/Measurement"), message
// encoding "cdr" with the sample's bytes as they came off the wire and
// schema encoding "omgidl" with the shipped IDL; the view channels in
// "json"; log_time and publish_time on the run clock. The file itself is a
// RunMcap (run_mcap.hpp): chunked, compressed, indexed; a failed write stops
// the record, not the run.

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "record/run_mcap.hpp"
#include "record/run_observer.hpp"

namespace shoal::record {

class McapSink : public ObserverSink {
 public:
  /// Opens `path` for writing; throws mcap::McapError naming it.
  explicit McapSink(const std::string& path, mcap::WriterOptions options = {});

  void OnRun(std::uint64_t run_id, const Scenario& scenario, const view::ViewModel& model) override;
  void OnSample(const dds::TapSample& s, std::uint64_t log_time_ns) override;
  void OnView(const view::ViewMessage& m) override;

  using Attachment = RunMcap::Attachment;
  /// Attaches the files, writes `metadata` as the "shoal.run" metadata
  /// record, and closes the file. Call once, after the observer stopped.
  void Finish(const std::vector<Attachment>& attachments,
              const std::map<std::string, std::string>& metadata);

  std::uint64_t messages() const noexcept { return file_.messages(); }
  /// Messages recorded on the channel of `topic` ("/shoal/drone/3/Measurement").
  std::uint64_t MessagesOn(const std::string& topic) const { return file_.MessagesOn(topic); }
  const RunMcap& file() const noexcept { return file_; }
  /// Why writing stopped, "" while it has not.
  const std::string& error() const noexcept { return file_.error(); }

 private:
  RunMcap file_;
  std::map<std::pair<const void*, std::int32_t>, std::uint16_t> cdr_;  // by (topic, drone)
};

}  // namespace shoal::record
