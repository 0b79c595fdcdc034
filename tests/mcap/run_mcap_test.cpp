// SPDX-License-Identifier: Apache-2.0
// RunMcap (record/run_mcap.hpp): a run's record without DDS — the view
// channels made on first use, other channels with their schemas, the
// attachments and metadata; and a write that fails stops the record with a
// reason, never the caller.
#include "record/run_mcap.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "mcap/mcap_reader.hpp"
#include "mcap_test_util.hpp"

using namespace shoal;
using namespace shoal::mcap::test;

namespace {

Scenario Load(const std::string& name) {
  return LoadScenario(std::string(SHOAL_SCENARIOS_DIR) + "/" + name + ".yaml");
}

}  // namespace

TEST_CASE("run mcap: view channels, a channel of its own schema, attachments and metadata",
          "[mcap]") {
  const Scenario s = Load("paper-complete");
  TempFile file("run-mcap");
  TempFile attached("run-mcap-attached");
  std::ofstream(attached.str()) << "{\"result\": \"ok\"}";
  {
    record::RunMcap rec(file.str());
    rec.OnRun(5, s, "{\"scene\": 1}");
    rec.WriteView({view::ViewChannel::kFrame, 10, "{\"step\": 0}"});
    rec.WriteView({view::ViewChannel::kFrame, 20, "{\"step\": 1}"});
    const auto ch = rec.AddChannel("/x", {"x::X", "omgidl", "struct X { long a; };"}, "cdr");
    REQUIRE(ch);
    const std::byte payload[] = {std::byte{1}, std::byte{2}};
    rec.Write(*ch, 30, payload);
    rec.Finish({{"summary.json", "application/json", attached.str()},
                {"missing.json", "application/json", attached.str() + ".nope"}},
               {{"result", "ok"}});
    CHECK(rec.error().empty());
    CHECK(rec.messages() == 4);
  }
  mcap::Reader r(file.str());
  mcap::MessageView m;
  std::map<std::string, int> by_topic;
  std::vector<std::uint32_t> frame_sequences;
  while (r.Next(m)) {
    const std::string topic = r.channels().at(m.channel_id).topic;
    ++by_topic[topic];
    if (topic == "/shoal/view/frame") frame_sequences.push_back(m.sequence);
  }
  CHECK(r.complete());
  CHECK(by_topic ==
        std::map<std::string, int>{{"/shoal/view/scene", 1}, {"/shoal/view/frame", 2}, {"/x", 1}});
  CHECK(frame_sequences == std::vector<std::uint32_t>{0, 1});
  for (const auto& [id, c] : r.channels()) {
    const mcap::SchemaRecord& sc = r.schemas().at(c.schema_id);
    if (c.topic == "/x") {
      CHECK(c.message_encoding == "cdr");
      CHECK(sc.name == "x::X");
      CHECK(sc.encoding == "omgidl");
    } else {
      CHECK(c.message_encoding == "json");
      CHECK(sc.encoding == "jsonschema");
    }
  }
  REQUIRE(r.attachments().size() == 1);  // the missing file is skipped
  CHECK(r.attachments()[0].name == "summary.json");
  CHECK(r.attachments()[0].data == "{\"result\": \"ok\"}");
  std::map<std::string, std::map<std::string, std::string>> meta;
  for (const mcap::MetadataRecord& md : r.metadata()) meta[md.name] = md.values;
  CHECK(meta.at("shoal.scenario").at("name") == s.name);
  CHECK(meta.at("shoal.scenario").at("run_id") == "5");
  CHECK(meta.at("shoal.run").at("result") == "ok");
}

TEST_CASE("run mcap: a full disk stops the record with its reason, and nothing throws", "[mcap]") {
  REQUIRE(std::filesystem::exists("/dev/full"));  // Linux: every write fails with ENOSPC
  const Scenario s = Load("paper-complete");
  // Small chunks, so that the writer meets the full disk within a few writes.
  mcap::WriterOptions o;
  o.chunk_size = 64;
  record::RunMcap rec("/dev/full", o);
  rec.OnRun(1, s, std::string(200, ' '));
  for (int i = 0; i < 100; ++i)
    rec.WriteView(
        {view::ViewChannel::kFrame, static_cast<std::uint64_t>(i), std::string(100, 'x')});
  REQUIRE_FALSE(rec.error().empty());
  const std::string reason = rec.error();
  const std::uint64_t written = rec.messages();
  CHECK(written < 100);
  CHECK_FALSE(rec.AddChannel("/y", {"y", "omgidl", "struct Y { long a; };"}, "cdr"));
  rec.WriteView({view::ViewChannel::kFrame, 1000, "{}"});
  CHECK(rec.messages() == written);
  CHECK_NOTHROW(rec.Finish({}, {}));
  CHECK(rec.error() == reason);  // the first reason stays
}

TEST_CASE("run mcap: the per-step channels that hold fewer messages than steps are named",
          "[mcap]") {
  TempFile file("run-mcap-short");
  record::RunMcap rec(file.str());
  const std::vector<int> ids{1, 2};
  const std::vector<std::string> per_step = record::PerStepChannels(ids);
  CHECK(per_step ==
        std::vector<std::string>{"/shoal/GroundTruth", "/shoal/drone/1/Measurement",
                                 "/shoal/drone/1/ThrustCommand", "/shoal/drone/1/DroneTelemetry",
                                 "/shoal/drone/2/Measurement", "/shoal/drone/2/ThrustCommand",
                                 "/shoal/drone/2/DroneTelemetry"});
  const std::byte payload[] = {std::byte{0}};
  for (const std::string& topic : per_step) {
    const auto ch = rec.AddChannel(topic, {"t", "omgidl", "struct T { long a; };"}, "cdr");
    REQUIRE(ch);
    // Drone 2's Measurement lacks one step; every other channel has all 5.
    const int n = topic == "/shoal/drone/2/Measurement" ? 4 : 5;
    for (int k = 0; k < n; ++k) rec.Write(*ch, static_cast<std::uint64_t>(k), payload);
  }
  CHECK(rec.MessagesOn("/shoal/drone/1/Measurement") == 5);
  CHECK(rec.MessagesOn("/shoal/nothing") == 0);
  CHECK(record::ShortChannels(rec, ids, 5) ==
        std::map<std::string, std::uint64_t>{{"/shoal/drone/2/Measurement", 4}});
  CHECK(record::ShortChannels(rec, ids, 4).empty());
  // A drone with no channel at all lacks every step.
  const std::vector<int> three{1, 2, 3};
  const auto short3 = record::ShortChannels(rec, three, 5);
  CHECK(short3.size() == 4);
  CHECK(short3.at("/shoal/drone/3/DroneTelemetry") == 0);
  rec.Finish({}, {});
}
