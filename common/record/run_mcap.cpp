// SPDX-License-Identifier: Apache-2.0
#include "record/run_mcap.hpp"

#include <spdlog/spdlog.h>

#include <fstream>
#include <iterator>

namespace shoal::record {
namespace {

std::span<const std::byte> Bytes(std::string_view s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

}  // namespace

RunMcap::RunMcap(const std::string& path, mcap::WriterOptions options)
    : writer_(std::make_unique<mcap::Writer>(path, std::move(options))) {}

void RunMcap::Fail(const std::exception& e) {
  if (!error_.empty()) return;
  error_ = e.what();
  spdlog::error("run.mcap: {} (recording stops here; the run goes on)", error_);
}

std::uint16_t RunMcap::SchemaOf(const Schema& schema) {
  const auto it = schemas_.find(schema.name);
  if (it != schemas_.end()) return it->second;
  const std::uint16_t id = writer_->AddSchema(schema.name, schema.encoding, schema.data);
  schemas_.emplace(schema.name, id);
  return id;
}

void RunMcap::OnRun(std::uint64_t run_id, const Scenario& scenario, const std::string& scene_json) {
  if (!error_.empty()) return;
  try {
    writer_->AddMetadata("shoal.scenario", {{"run_id", std::to_string(run_id)},
                                            {"name", scenario.name},
                                            {"source", scenario.source},
                                            {"steps", std::to_string(scenario.Steps())}});
  } catch (const std::exception& e) {
    Fail(e);
    return;
  }
  WriteView({view::ViewChannel::kScene, 0, scene_json});
}

std::optional<std::uint16_t> RunMcap::AddChannel(const std::string& topic, const Schema& schema,
                                                 const std::string& message_encoding) {
  if (!error_.empty()) return std::nullopt;
  try {
    const std::uint16_t id = writer_->AddChannel(SchemaOf(schema), topic, message_encoding);
    if (sequence_.size() <= id) sequence_.resize(id + 1u, 0);
    channels_.emplace(topic, id);
    return id;
  } catch (const std::exception& e) {
    Fail(e);
    return std::nullopt;
  }
}

void RunMcap::Write(std::uint16_t channel, std::uint64_t log_time_ns,
                    std::span<const std::byte> data) {
  if (!error_.empty()) return;
  try {
    writer_->Write(channel, sequence_.at(channel)++, log_time_ns, log_time_ns, data);
    ++messages_;
  } catch (const std::exception& e) {
    Fail(e);
  }
}

std::uint64_t RunMcap::MessagesOn(const std::string& topic) const {
  const auto it = channels_.find(topic);
  return it == channels_.end() ? 0 : sequence_.at(it->second);
}

void RunMcap::WriteView(const view::ViewMessage& m) {
  if (!error_.empty()) return;
  const view::ViewChannelInfo& info = view::Info(m.channel);
  const std::string topic(info.topic);
  auto it = views_.find(topic);
  if (it == views_.end()) {
    const auto id =
        AddChannel(topic, {std::string(info.schema_name), "jsonschema", info.schema}, "json");
    if (!id) return;
    it = views_.emplace(topic, *id).first;
  }
  Write(it->second, m.log_time_ns, Bytes(m.json));
}

void RunMcap::Finish(const std::vector<Attachment>& attachments,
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

std::vector<std::string> PerStepChannels(std::span<const int> drone_ids) {
  std::vector<std::string> out{"/shoal/GroundTruth"};
  for (const int id : drone_ids)
    for (const char* t : {"Measurement", "ThrustCommand", "DroneTelemetry"})
      out.push_back("/shoal/drone/" + std::to_string(id) + "/" + t);
  return out;
}

std::map<std::string, std::uint64_t> ShortChannels(const RunMcap& file,
                                                   std::span<const int> drone_ids,
                                                   std::uint64_t steps) {
  std::map<std::string, std::uint64_t> out;
  for (const std::string& topic : PerStepChannels(drone_ids)) {
    const std::uint64_t n = file.MessagesOn(topic);
    if (n < steps) out.emplace(topic, n);
  }
  return out;
}

}  // namespace shoal::record
