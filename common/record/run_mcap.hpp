// SPDX-License-Identifier: Apache-2.0
#pragma once
// RunMcap: a run's record as an MCAP file (run.mcap), without DDS.
//
// Channels are made on first use, each with its schema (one schema record
// per schema name); the view channels (view/view_channels.hpp) are written
// as JSON. Chunked and zstd-compressed, with a summary and indexes
// (mcap/mcap_writer.hpp). Finish() attaches the run folder's files and
// closes the file. The supervisor's McapSink (mcap_sink.hpp) adds the DDS
// topics' CDR channels; the in-process harness (shoal-sim) has no topics and
// writes the view channels alone.
//
// A write that fails (a full disk) does not stop the run: the record stops,
// keeps the reason (error()) and the file is closed as far as it got.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mcap/mcap_writer.hpp"
#include "scenario/scenario.hpp"
#include "view/view_model.hpp"

namespace shoal::record {

class RunMcap {
 public:
  /// Opens `path` for writing; throws mcap::McapError naming it.
  explicit RunMcap(const std::string& path, mcap::WriterOptions options = {});

  /// The run begins: its scenario as metadata ("shoal.scenario") and the
  /// view's scene as the first message of /shoal/view/scene.
  void OnRun(std::uint64_t run_id, const Scenario& scenario, const std::string& scene_json);

  struct Schema {
    std::string name;      ///< "shoal::GroundTruth"
    std::string encoding;  ///< "omgidl"
    std::string_view data;
  };
  /// A channel for `topic` (made with its schema); none once writing failed.
  std::optional<std::uint16_t> AddChannel(const std::string& topic, const Schema& schema,
                                          const std::string& message_encoding);
  /// One message on a channel from AddChannel; log and publish time alike.
  void Write(std::uint16_t channel, std::uint64_t log_time_ns, std::span<const std::byte> data);
  /// A message of a view channel (JSON, its channel made on first use).
  void WriteView(const view::ViewMessage& m);

  struct Attachment {
    std::string name;        ///< "summary.json"
    std::string media_type;  ///< "application/json"
    std::string path;        ///< file to read; a missing file is skipped
  };
  /// Attaches the files, writes `metadata` as the "shoal.run" metadata
  /// record, and closes the file. Call once, at the end.
  void Finish(const std::vector<Attachment>& attachments,
              const std::map<std::string, std::string>& metadata);

  std::uint64_t messages() const noexcept { return messages_; }
  /// Messages written so far on the channel of `topic` (0 for a topic
  /// without a channel).
  std::uint64_t MessagesOn(const std::string& topic) const;
  /// Why writing stopped, "" while it has not.
  const std::string& error() const noexcept { return error_; }

 private:
  std::uint16_t SchemaOf(const Schema& schema);
  void Fail(const std::exception& e);

  std::unique_ptr<mcap::Writer> writer_;
  std::map<std::string, std::uint16_t> schemas_;   // by schema name
  std::vector<std::uint32_t> sequence_;            // by channel id: messages written
  std::map<std::string, std::uint16_t> channels_;  // every channel, by topic
  std::map<std::string, std::uint16_t> views_;     // view channels, by topic
  std::uint64_t messages_ = 0;
  std::string error_;
};

/// The channels of a distributed run that carry one message per step:
/// "/shoal/GroundTruth", and each drone's Measurement, ThrustCommand and
/// DroneTelemetry.
std::vector<std::string> PerStepChannels(std::span<const int> drone_ids);

/// Those of them on which `file` holds fewer than `steps` messages, with the
/// count it holds: what the record lacks, to be named (the recorder fell
/// behind a writer's history, or the process never sent them).
std::map<std::string, std::uint64_t> ShortChannels(const RunMcap& file,
                                                   std::span<const int> drone_ids,
                                                   std::uint64_t steps);

}  // namespace shoal::record
