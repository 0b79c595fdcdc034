#pragma once
// McapSink: a run observed into an MCAP file (run.mcap).
//
// One channel per topic and drone ("/shoal/drone/3/Measurement"), message
// encoding "cdr" with the sample's bytes as they came off the wire and
// schema encoding "omgidl" with the shipped IDL; the view channels
// (view/view_channels.hpp) in "json"; log_time and publish_time on the run
// clock. Chunked and zstd-compressed, with a summary and indexes
// (mcap/mcap_writer.hpp). Finish() attaches the run folder's files and
// closes the file.
//
// A write that fails (a full disk) does not stop the run: the sink stops
// writing, keeps the reason (error()) and the file is closed as far as it got.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mcap/mcap_writer.hpp"
#include "record/run_observer.hpp"

namespace shoal::record {

class McapSink : public ObserverSink {
 public:
  /// Opens `path` for writing; throws mcap::McapError naming it.
  explicit McapSink(const std::string& path, mcap::WriterOptions options = {});

  void OnRun(std::uint64_t run_id, const Scenario& scenario, const view::ViewModel& model) override;
  void OnSample(const dds::TapSample& s, std::uint64_t log_time_ns) override;
  void OnView(const view::ViewMessage& m) override;

  struct Attachment {
    std::string name;        ///< "summary.json"
    std::string media_type;  ///< "application/json"
    std::string path;        ///< file to read; a missing file is skipped
  };
  /// Attaches the files, writes `metadata` as the "shoal.run" metadata
  /// record, and closes the file. Call once, after the observer stopped.
  void Finish(const std::vector<Attachment>& attachments,
              const std::map<std::string, std::string>& metadata);

  std::uint64_t messages() const noexcept { return messages_; }
  /// Why writing stopped, "" while it has not.
  const std::string& error() const noexcept { return error_; }

 private:
  struct Channel {
    std::uint16_t id = 0;
    std::uint32_t sequence = 0;
  };
  std::uint16_t SchemaOf(const std::string& name, const std::string& encoding,
                         std::string_view data);
  Channel& ChannelOf(const std::string& topic, std::uint16_t schema, const char* encoding);
  void Write(Channel& c, std::uint64_t log_time_ns, std::span<const std::byte> data);
  void Fail(const std::exception& e);

  std::unique_ptr<mcap::Writer> writer_;
  std::map<std::string, std::uint16_t> schemas_;                 // by schema name
  std::map<std::pair<const void*, std::int32_t>, Channel> cdr_;  // by (topic, drone)
  std::map<std::string, Channel> json_;                          // by view topic
  std::uint64_t messages_ = 0;
  std::string error_;
};

}  // namespace shoal::record
