#include "record/mcap_sink.hpp"

#include <spdlog/spdlog.h>

#include <fstream>
#include <iterator>

#include "idl_texts.hpp"

namespace shoal::record {
namespace {

std::span<const std::byte> Bytes(std::string_view s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

}  // namespace

McapSink::McapSink(const std::string& path, mcap::WriterOptions options)
    : writer_(std::make_unique<mcap::Writer>(path, std::move(options))) {}

void McapSink::Fail(const std::exception& e) {
  if (!error_.empty()) return;
  error_ = e.what();
  spdlog::error("run.mcap: {} (recording stops here; the run goes on)", error_);
}

std::uint16_t McapSink::SchemaOf(const std::string& name, const std::string& encoding,
                                 std::string_view data) {
  const auto it = schemas_.find(name);
  if (it != schemas_.end()) return it->second;
  const std::uint16_t id = writer_->AddSchema(name, encoding, data);
  schemas_.emplace(name, id);
  return id;
}

McapSink::Channel& McapSink::ChannelOf(const std::string& topic, std::uint16_t schema,
                                       const char* encoding) {
  Channel c;
  c.id = writer_->AddChannel(schema, topic, encoding);
  return json_.emplace(topic, c).first->second;
}

void McapSink::Write(Channel& c, std::uint64_t log_time_ns, std::span<const std::byte> data) {
  writer_->Write(c.id, c.sequence++, log_time_ns, log_time_ns, data);
  ++messages_;
}

void McapSink::OnRun(std::uint64_t run_id, const Scenario& scenario, const view::ViewModel& model) {
  if (!error_.empty()) return;
  try {
    writer_->AddMetadata("shoal.scenario", {{"run_id", std::to_string(run_id)},
                                            {"name", scenario.name},
                                            {"source", scenario.source},
                                            {"steps", std::to_string(scenario.Steps())}});
    OnView({view::ViewChannel::kScene, 0, model.SceneJson()});
  } catch (const std::exception& e) {
    Fail(e);
  }
}

void McapSink::OnSample(const dds::TapSample& s, std::uint64_t log_time_ns) {
  if (!error_.empty() || !s.valid) return;
  try {
    const auto key = std::pair<const void*, std::int32_t>(s.topic, s.drone_id);
    auto it = cdr_.find(key);
    if (it == cdr_.end()) {
      const std::string type(s.topic->info->type);
      const std::uint16_t schema = SchemaOf(type, "omgidl", idl::IdlTextOf(type));
      Channel c;
      c.id = writer_->AddChannel(schema, ChannelTopic(*s.topic, s.drone_id), "cdr");
      it = cdr_.emplace(key, c).first;
    }
    Write(it->second, log_time_ns, s.cdr);
  } catch (const std::exception& e) {
    Fail(e);
  }
}

void McapSink::OnView(const view::ViewMessage& m) {
  if (!error_.empty()) return;
  try {
    const view::ViewChannelInfo& info = view::Info(m.channel);
    const std::string topic(info.topic);
    auto it = json_.find(topic);
    Channel& c =
        it != json_.end()
            ? it->second
            : ChannelOf(topic, SchemaOf(std::string(info.schema_name), "jsonschema", info.schema),
                        "json");
    Write(c, m.log_time_ns, Bytes(m.json));
  } catch (const std::exception& e) {
    Fail(e);
  }
}

void McapSink::Finish(const std::vector<Attachment>& attachments,
                      const std::map<std::string, std::string>& metadata) {
  try {
    if (error_.empty()) {
      for (const Attachment& a : attachments) {
        std::ifstream in(a.path, std::ios::binary);
        if (!in) continue;
        const std::string body((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
        writer_->Attach(a.name, a.media_type, Bytes(body), 0, 0);
      }
      writer_->AddMetadata("shoal.run", metadata);
    }
    writer_->Close();
  } catch (const std::exception& e) {
    Fail(e);
  }
}

}  // namespace shoal::record
