// SPDX-License-Identifier: Apache-2.0
#include "foxglove_sink.hpp"

#include "idl_texts.hpp"

namespace shoal::view {

FoxgloveSink::FoxgloveSink(FoxgloveServer& server) : server_(server) {
  for (const ViewChannelInfo& c : ViewChannels()) {
    view_[c.channel] = server_.Advertise({std::string(c.topic), "json", std::string(c.schema_name),
                                          std::string(c.schema), "jsonschema", c.latched});
  }
}

void FoxgloveSink::OnRun(std::uint64_t, const Scenario&, const ViewModel& model) {
  OnView({ViewChannel::kScene, 0, model.SceneJson()});
}

void FoxgloveSink::OnSample(const dds::TapSample& s, std::uint64_t log_time_ns) {
  if (!s.valid) return;
  const auto key = std::pair<const void*, std::int32_t>(s.topic, s.drone_id);
  auto it = cdr_.find(key);
  if (it == cdr_.end()) {
    const std::string type(s.topic->info->type);
    const std::uint32_t id =
        server_.Advertise({record::ChannelTopic(*s.topic, s.drone_id), "cdr", type,
                           std::string(idl::IdlTextOf(type)), "omgidl", false});
    it = cdr_.emplace(key, id).first;
  }
  server_.Publish(it->second, log_time_ns, s.cdr);
  ++published_;
}

void FoxgloveSink::OnView(const ViewMessage& m) {
  server_.Publish(view_.at(m.channel), m.log_time_ns,
                  std::as_bytes(std::span(m.json.data(), m.json.size())));
  ++published_;
}

}  // namespace shoal::view
