// SPDX-License-Identifier: Apache-2.0
#include "record/mcap_sink.hpp"

#include "idl_texts.hpp"

namespace shoal::record {

McapSink::McapSink(const std::string& path, mcap::WriterOptions options)
    : file_(path, std::move(options)) {}

void McapSink::OnRun(std::uint64_t run_id, const Scenario& scenario, const view::ViewModel& model) {
  file_.OnRun(run_id, scenario, model.SceneJson());
}

void McapSink::OnSample(const dds::TapSample& s, std::uint64_t log_time_ns) {
  if (!error().empty() || !s.valid) return;
  const auto key = std::pair<const void*, std::int32_t>(s.topic, s.drone_id);
  auto it = cdr_.find(key);
  if (it == cdr_.end()) {
    const std::string type(s.topic->info->type);
    const auto id = file_.AddChannel(ChannelTopic(*s.topic, s.drone_id),
                                     {type, "omgidl", idl::IdlTextOf(type)}, "cdr");
    if (!id) return;
    it = cdr_.emplace(key, *id).first;
  }
  file_.Write(it->second, log_time_ns, s.cdr);
}

void McapSink::OnView(const view::ViewMessage& m) { file_.WriteView(m); }

void McapSink::Finish(const std::vector<Attachment>& attachments,
                      const std::map<std::string, std::string>& metadata) {
  file_.Finish(attachments, metadata);
}

}  // namespace shoal::record
