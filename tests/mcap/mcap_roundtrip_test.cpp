// SPDX-License-Identifier: Apache-2.0
// The MCAP writer and reader together (mcap/mcap_writer.hpp,
// mcap/mcap_reader.hpp): what goes in comes out, in file order, with the
// summary's statistics; the writer's errors.
#include <fmt/format.h>

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_writer.hpp"
#include "mcap_test_util.hpp"

using namespace shoal::mcap;
using namespace shoal::mcap::test;

namespace {

struct Sent {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::string data;
  bool operator==(const Sent&) const = default;
};

void Send(Writer& w, std::vector<Sent>& sent, const Sent& m) {
  w.Write(m.channel, m.sequence, m.log_time, m.publish_time, AsBytes(m.data));
  sent.push_back(m);
}

std::vector<Sent> ReadAll(Reader& r) {
  std::vector<Sent> got;
  MessageView m;
  while (r.Next(m)) {
    got.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time, AsString(m.data)});
  }
  return got;
}

// A payload of every byte value, zeros included.
std::string AllBytes() {
  std::string s;
  for (int i = 0; i < 256; ++i) s.push_back(static_cast<char>(i));
  return s;
}

}  // namespace

TEST_CASE("mcap: schemas, channels, messages, attachments and metadata come back as written",
          "[mcap]") {
  const Compression compression = GENERATE(Compression::kZstd, Compression::kNone);
  TempFile f(compression == Compression::kZstd ? "roundtrip-zstd" : "roundtrip-none");
  std::vector<Sent> sent;
  const std::string idl = "module shoal { struct GroundTruth { long long step; }; };";
  {
    WriterOptions options;
    options.profile = "shoal-test";
    options.library = "shoal 0.1";
    options.compression = compression;
    Writer w(f.str(), options);
    CHECK(w.AddSchema("shoal::GroundTruth", "omgidl", idl) == 1);
    CHECK(w.AddSchema("shoal.ViewFrame", "jsonschema", R"({"type": "object"})") == 2);
    CHECK(w.AddChannel(1, "/shoal/GroundTruth", "cdr", {{"partition", "run"}, {"qos", "r"}}) == 0);
    CHECK(w.AddChannel(2, "/shoal/view/frame", "json") == 1);
    CHECK(w.AddChannel(0, "/raw", "") == 2);  // no schema
    Send(w, sent, {0, 1, 1000, 1000, AllBytes()});
    Send(w, sent, {1, 1, 1000, 999, R"({"t": 0.0})"});
    Send(w, sent, {2, 7, 2000, 2000, ""});  // an empty message
    w.Attach("scene.json", "application/json", AsBytes(R"({"walls": []})"), 1500, 1400);
    w.AddMetadata("run", {{"scenario", "paper-formation"}, {"seed", "7"}});
    w.AddMetadata("empty", {});
    // A channel added while a chunk is open: its record precedes its messages.
    CHECK(w.AddChannel(1, "/shoal/events", "json") == 3);
    Send(w, sent, {3, 1, 1500, 1500, R"({"message": "drone 3 lost"})"});  // out of time order
    Send(w, sent, {0, 2, 3000, 3000, std::string("\0\0\x01", 3)});
    CHECK(w.messages() == 5);
    w.Close();
    w.Close();  // idempotent
  }
  Reader r(f.str());
  CHECK(r.profile() == "shoal-test");
  CHECK(r.library() == "shoal 0.1");
  CHECK(r.complete());
  CHECK(ReadAll(r) == sent);

  REQUIRE(r.schemas().size() == 2);
  CHECK(r.schemas().at(1).name == "shoal::GroundTruth");
  CHECK(r.schemas().at(1).encoding == "omgidl");
  CHECK(r.schemas().at(1).data == idl);
  CHECK(r.schemas().at(2).encoding == "jsonschema");
  REQUIRE(r.channels().size() == 4);
  const ChannelRecord& gt = r.channels().at(0);
  CHECK(gt.topic == "/shoal/GroundTruth");
  CHECK(gt.message_encoding == "cdr");
  CHECK(gt.schema_id == 1);
  CHECK(gt.metadata == std::map<std::string, std::string>{{"partition", "run"}, {"qos", "r"}});
  CHECK(r.channels().at(2).schema_id == 0);
  CHECK(r.channels().at(3).topic == "/shoal/events");

  REQUIRE(r.attachments().size() == 1);
  const AttachmentRecord& a = r.attachments()[0];
  CHECK(a.name == "scene.json");
  CHECK(a.media_type == "application/json");
  CHECK(a.data == R"({"walls": []})");
  CHECK(a.log_time == 1500);
  CHECK(a.create_time == 1400);
  REQUIRE(r.metadata().size() == 2);
  CHECK(r.metadata()[0].name == "run");
  CHECK(r.metadata()[0].values.at("scenario") == "paper-formation");
  CHECK(r.metadata()[1].values.empty());

  REQUIRE(r.statistics());
  const Statistics& s = *r.statistics();
  CHECK(s.message_count == 5);
  CHECK(s.schema_count == 2);
  CHECK(s.channel_count == 4);
  CHECK(s.attachment_count == 1);
  CHECK(s.metadata_count == 2);
  CHECK(s.chunk_count == 1);
  CHECK(s.message_start_time == 1000);
  CHECK(s.message_end_time == 3000);
  CHECK(s.channel_message_counts ==
        std::map<std::uint16_t, std::uint64_t>{{0, 2}, {1, 1}, {2, 1}, {3, 1}});
}

TEST_CASE("mcap: many messages span several chunks and come back in order", "[mcap]") {
  const Compression compression = GENERATE(Compression::kZstd, Compression::kNone);
  TempFile f(compression == Compression::kZstd ? "chunks-zstd" : "chunks-none");
  constexpr int kSteps = 1500, kChannels = 12;
  std::vector<Sent> sent;
  std::uint64_t chunks = 0;
  {
    WriterOptions options;
    options.compression = compression;
    options.chunk_size = 4096;
    Writer w(f.str(), options);
    const std::uint16_t schema = w.AddSchema("shoal::Measurement", "omgidl", "struct M {};");
    for (int c = 0; c < kChannels; ++c) w.AddChannel(schema, fmt::format("/c{}", c), "cdr");
    for (int step = 0; step < kSteps; ++step) {
      for (int c = 0; c < kChannels; ++c) {
        const auto t = static_cast<std::uint64_t>(step) * 10'000'000;  // 10 ms steps
        Send(w, sent,
             {static_cast<std::uint16_t>(c), static_cast<std::uint32_t>(step), t, t,
              fmt::format("step {} channel {} ", step, c) +
                  std::string(static_cast<std::size_t>((step * 7 + c) % 97), 'x')});
      }
    }
    chunks = w.chunks();  // the last chunk is still open
    CHECK(w.messages() == sent.size());
  }
  CHECK(chunks > 2);
  Reader r(f.str());
  CHECK(ReadAll(r) == sent);
  REQUIRE(r.statistics());
  CHECK(r.statistics()->message_count == sent.size());
  CHECK(r.statistics()->chunk_count == chunks + 1);
  CHECK(r.statistics()->message_start_time == 0);
  CHECK(r.statistics()->message_end_time == (kSteps - 1) * 10'000'000ull);
  for (const auto& [channel, count] : r.statistics()->channel_message_counts) {
    CHECK(count == static_cast<std::uint64_t>(kSteps));
  }
}

TEST_CASE("mcap: a file without messages is complete and says so", "[mcap]") {
  TempFile f("empty");
  {
    Writer w(f.str());
    w.AddChannel(w.AddSchema("s", "jsonschema", "{}"), "/quiet", "json");
  }  // the destructor closes the file
  Reader r(f.str());
  CHECK(r.complete());
  MessageView m;
  CHECK_FALSE(r.Next(m));
  CHECK_FALSE(r.Next(m));  // and stays at the end
  CHECK(r.channels().size() == 1);
  REQUIRE(r.statistics());
  CHECK(r.statistics()->message_count == 0);
  CHECK(r.statistics()->chunk_count == 0);
  CHECK(r.statistics()->message_start_time == 0);
  CHECK(r.statistics()->message_end_time == 0);
  CHECK(r.statistics()->channel_message_counts == std::map<std::uint16_t, std::uint64_t>{{0, 0}});

  TempFile bare("bare");
  Writer(bare.str()).Close();
  Reader b(bare.str());
  CHECK_FALSE(b.Next(m));
  CHECK(b.channels().empty());
}

TEST_CASE("mcap: the writer names an unknown channel or schema, and refuses after Close",
          "[mcap]") {
  TempFile f("writer-errors");
  Writer w(f.str());
  const std::uint16_t schema = w.AddSchema("s", "jsonschema", "{}");
  CHECK_THROWS_WITH(w.AddChannel(5, "/x", "json"), Catch::Contains("unknown schema id 5") &&
                                                       Catch::Contains(f.str()) &&
                                                       Catch::Contains("/x"));
  const std::uint16_t channel = w.AddChannel(schema, "/ok", "json");
  const std::string payload = "{}";
  CHECK_THROWS_WITH(w.Write(3, 0, 0, 0, AsBytes(payload)),
                    Catch::Contains("unknown channel id 3") && Catch::Contains(f.str()));
  w.Write(channel, 0, 0, 0, AsBytes(payload));
  w.Close();
  CHECK_THROWS_WITH(w.Write(channel, 1, 1, 1, AsBytes(payload)), Catch::Contains("closed"));
  CHECK_THROWS_AS(w.AddSchema("t", "", ""), McapError);
  CHECK_NOTHROW(w.Close());
  Reader r(f.str());
  MessageView m;
  CHECK(r.Next(m));
  CHECK_FALSE(r.Next(m));
}

TEST_CASE("mcap: a writer that cannot create its file, or has no chunk size, says why", "[mcap]") {
  const std::string path = "/nonexistent-dir/run.mcap";
  CHECK_THROWS_WITH(Writer(path), Catch::Contains(path) && Catch::Contains("cannot create"));
  TempFile f("bad-options");
  WriterOptions zero;
  zero.chunk_size = 0;
  CHECK_THROWS_WITH(Writer(f.str(), zero), Catch::Contains("chunk_size"));
  WriterOptions level;
  level.zstd_level = 99;
  CHECK_THROWS_WITH(Writer(f.str(), level), Catch::Contains("zstd level 99"));
  CHECK_THROWS_WITH(Reader("/nonexistent-dir/run.mcap"),
                    Catch::Contains(path) && Catch::Contains("cannot open"));
}
