// SPDX-License-Identifier: Apache-2.0
// Writes MCAP files of known content for a reader that is not shoal's
// (tests/node/read_mcap_sample.mjs, @mcap/core): several channels on two
// schemas and one without, more than two chunks, an attachment, metadata,
// log times past 2^53 ns; once with zstd chunks and once stored. Beside them,
// sample.json holds what the files must contain.
//
//   mcap_sample DIR   ->  DIR/sample-zstd.mcap, DIR/sample-none.mcap, DIR/sample.json
#include <fmt/format.h>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcap/mcap_writer.hpp"

namespace {

using nlohmann::json;
using shoal::mcap::Compression;
using shoal::mcap::Writer;
using shoal::mcap::WriterOptions;

constexpr std::uint64_t kEpoch = 1'700'000'000'000'000'000;  // log times past 2^53 [ns]
constexpr std::uint64_t kStep = 10'000'000;                  // 10 ms
constexpr int kSteps = 300;
constexpr std::uint64_t kChunkSize = 4096;

std::span<const std::byte> Bytes(const std::string& s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

std::string Hex(const std::string& s) {
  std::string out;
  for (const char c : s) out += fmt::format("{:02x}", static_cast<unsigned char>(c));
  return out;
}

struct Channel {
  std::uint16_t schema;
  std::string topic, encoding;
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::string data;
};

const std::vector<std::pair<std::string, std::string>> kSchemaEncodings = {
    {"shoal::GroundTruth", "omgidl"}, {"shoal.ViewFrame", "jsonschema"}};
const std::vector<std::string> kSchemaData = {
    "module shoal { struct GroundTruth { unsigned long long step; sequence<double> x; }; };",
    R"({"type": "object", "properties": {"t": {"type": "number"}}})"};
const std::vector<Channel> kChannels = {
    {1, "/shoal/GroundTruth", "cdr", {{"partition", "run"}}},
    {1, "/shoal/drone/1/Measurement", "cdr", {}},
    {1, "/shoal/drone/2/Measurement", "cdr", {{"drone", "2"}, {"rate_hz", "100"}}},
    {2, "/shoal/view/frame", "json", {}},
    {2, "/shoal/events", "json", {}},
    {0, "/raw", "json", {}},  // no schema
};

/// Every message of the sample: per step a CDR-like sample on each of the
/// first three channels (an encapsulation header, then bytes of every
/// value), every 10 steps a frame, now and then an event, and two on the
/// schemaless channel (one of them empty).
std::vector<Message> Messages() {
  std::vector<Message> out;
  std::uint32_t x = 7;
  std::vector<std::uint32_t> sequence(kChannels.size(), 0);
  const auto add = [&](std::uint16_t channel, std::uint64_t t, std::string data) {
    out.push_back({channel, ++sequence[channel], t, t - 1000, std::move(data)});
  };
  for (int step = 0; step < kSteps; ++step) {
    const std::uint64_t t = kEpoch + static_cast<std::uint64_t>(step) * kStep;
    for (std::uint16_t c = 0; c < 3; ++c) {
      std::string cdr("\x00\x01\x00\x00", 4);
      const int n = 24 + (step * 5 + c * 11) % 80;
      for (int i = 0; i < n; ++i) {
        x = x * 1664525u + 1013904223u;
        cdr.push_back(static_cast<char>(x >> 24));
      }
      add(c, t, std::move(cdr));
    }
    if (step % 10 == 0) add(3, t, fmt::format(R"({{"t": {}, "step": {}}})", step * 0.01, step));
    if (step % 97 == 0) add(4, t, fmt::format(R"({{"message": "event at step {}"}})", step));
    if (step == 0 || step == kSteps - 1) add(5, t, step == 0 ? "" : "[1, 2, 3]");
  }
  return out;
}

const std::string kAttachment = R"({"walls": [{"x0": 0, "y0": 0, "x1": 10, "y1": 0}]})";

/// Writes one file; returns its chunk count.
std::uint64_t WriteSample(const std::string& path, Compression compression,
                          const std::vector<Message>& messages) {
  WriterOptions options;
  options.profile = "";
  options.library = "shoal mcap_sample";
  options.compression = compression;
  options.chunk_size = kChunkSize;
  Writer w(path, options);
  for (std::size_t i = 0; i < kSchemaData.size(); ++i) {
    w.AddSchema(kSchemaEncodings[i].first, kSchemaEncodings[i].second, kSchemaData[i]);
  }
  for (const Channel& c : kChannels) w.AddChannel(c.schema, c.topic, c.encoding, c.metadata);
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const Message& m = messages[i];
    w.Write(m.channel, m.sequence, m.log_time, m.publish_time, Bytes(m.data));
    if (i == messages.size() / 2) {
      w.Attach("scene.json", "application/json", Bytes(kAttachment), m.log_time, kEpoch - 5);
      w.AddMetadata("run", {{"scenario", "paper-formation"}, {"seed", "7"}});
    }
  }
  w.AddMetadata("end", {});
  w.Close();
  return w.chunks();
}

json Expected(const std::vector<Message>& messages) {
  json j;
  j["library"] = "shoal mcap_sample";
  for (std::size_t i = 0; i < kSchemaData.size(); ++i) {
    j["schemas"].push_back({{"id", i + 1},
                            {"name", kSchemaEncodings[i].first},
                            {"encoding", kSchemaEncodings[i].second},
                            {"data", kSchemaData[i]}});
  }
  std::map<std::string, std::uint64_t> counts;
  for (std::size_t i = 0; i < kChannels.size(); ++i) {
    const Channel& c = kChannels[i];
    j["channels"].push_back({{"id", i},
                             {"schema_id", c.schema},
                             {"topic", c.topic},
                             {"message_encoding", c.encoding},
                             {"metadata", c.metadata}});
    counts[std::to_string(i)] = 0;
  }
  for (const Message& m : messages) {
    ++counts[std::to_string(m.channel)];
    // u64 times as strings: JSON numbers past 2^53 would lose digits.
    j["messages"].push_back({{"channel", m.channel},
                             {"sequence", m.sequence},
                             {"log_time", std::to_string(m.log_time)},
                             {"publish_time", std::to_string(m.publish_time)},
                             {"data", Hex(m.data)}});
  }
  const Message& middle = messages[messages.size() / 2];
  j["attachments"] = {{{"name", "scene.json"},
                       {"media_type", "application/json"},
                       {"log_time", std::to_string(middle.log_time)},
                       {"create_time", std::to_string(kEpoch - 5)},
                       {"data", Hex(kAttachment)}}};
  j["metadata"] = {{{"name", "run"}, {"values", {{"scenario", "paper-formation"}, {"seed", "7"}}}},
                   {{"name", "end"}, {"values", json::object()}}};
  j["statistics"] = {{"message_count", messages.size()},
                     {"schema_count", kSchemaData.size()},
                     {"channel_count", kChannels.size()},
                     {"attachment_count", 1},
                     {"metadata_count", 2},
                     {"message_start_time", std::to_string(messages.front().log_time)},
                     {"message_end_time", std::to_string(messages.back().log_time)},
                     {"channel_message_counts", counts}};
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: mcap_sample DIR\n");
    return 2;
  }
  try {
    const std::string dir = argv[1];
    const std::vector<Message> messages = Messages();
    json expected = Expected(messages);
    for (const auto& [name, compression] : {std::pair{"sample-zstd.mcap", Compression::kZstd},
                                            std::pair{"sample-none.mcap", Compression::kNone}}) {
      const std::uint64_t chunks = WriteSample(dir + "/" + name, compression, messages);
      expected["files"].push_back({{"name", name}, {"chunk_count", chunks}});
    }
    std::ofstream out(dir + "/sample.json");
    out << expected.dump(1) << "\n";
    if (!out.flush()) throw std::runtime_error(dir + "/sample.json: cannot write");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap_sample: %s\n", e.what());
    return 1;
  }
  return 0;
}
