// SPDX-License-Identifier: Apache-2.0
#include "dds/qos.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace shoal::dds {

Qos::Qos() : qos_(dds_create_qos()) {}
Qos::Qos(const Qos& other) : qos_(dds_create_qos()) { (void)dds_copy_qos(qos_, other.qos_); }
Qos& Qos::operator=(const Qos& other) {
  if (this != &other) (void)dds_copy_qos(qos_, other.qos_);
  return *this;
}
Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
Qos& Qos::operator=(Qos&& other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}
Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}

Qos& Qos::Reliable(dds_duration_t max_blocking_time) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, max_blocking_time);
  return *this;
}
Qos& Qos::BestEffort() {
  dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::KeepLast(std::int32_t depth) {
  if (depth <= 0)
    throw std::invalid_argument("Qos::KeepLast: depth must be > 0, got " + std::to_string(depth));
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::Volatile() {
  dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
  return *this;
}
Qos& Qos::TransientLocal() {
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}
Qos& Qos::Liveliness(dds_duration_t lease) {
  if (lease <= 0) {
    throw std::invalid_argument("Qos::Liveliness: lease must be > 0 ns, got " +
                                std::to_string(lease));
  }
  dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, lease);
  return *this;
}
Qos& Qos::Partitions(const std::vector<std::string>& names) {
  std::vector<const char*> ptrs;
  ptrs.reserve(names.size());
  for (const std::string& n : names) ptrs.push_back(n.c_str());
  dds_qset_partition(qos_, static_cast<uint32_t>(ptrs.size()),
                     ptrs.empty() ? nullptr : ptrs.data());
  return *this;
}

Qos SensorStreamQos() {
  Qos q;
  q.BestEffort().KeepLast(1).Volatile();
  return q;
}
Qos LockstepStreamQos(dds_duration_t liveliness_lease) {
  Qos q;
  q.Reliable().KeepLast(kLockstepDepth).Volatile().Liveliness(liveliness_lease);
  return q;
}
Qos CommandQos() {
  Qos q;
  q.Reliable().KeepLast(kCommandDepth).Volatile();
  return q;
}
Qos RunControlQos(dds_duration_t liveliness_lease) {
  Qos q;
  q.Reliable().KeepLast(1).TransientLocal().Liveliness(liveliness_lease);
  return q;
}
Qos StatusQos(dds_duration_t liveliness_lease) {
  Qos q;
  q.Reliable().KeepLast(1).TransientLocal().Liveliness(liveliness_lease);
  return q;
}
Qos RecordingQos(std::int32_t depth) {
  Qos q;
  q.Reliable().KeepLast(depth).TransientLocal();
  return q;
}

Qos MakeQos(Profile profile, const QosOptions& options) {
  switch (profile) {
    case Profile::kSensorStream:
      return SensorStreamQos();
    case Profile::kLockstepStream:
      return LockstepStreamQos(options.liveliness_lease);
    case Profile::kCommand:
      return CommandQos();
    case Profile::kRunControl:
      return RunControlQos(options.liveliness_lease);
    case Profile::kStatus:
      return StatusQos(options.liveliness_lease);
    case Profile::kRecording:
      return RecordingQos(options.recording_depth);
  }
  throw std::invalid_argument("MakeQos: unknown profile " +
                              std::to_string(static_cast<int>(profile)));
}

std::string TopicTable() {
  std::size_t w_name = 5, w_type = 4, w_prof = 7, w_part = 9, w_dir = 9;
  for (const TopicInfo& t : kTopics) {
    w_name = std::max(w_name, t.name.size());
    w_type = std::max(w_type, t.type.size());
    w_prof = std::max(w_prof, ProfileName(t.profile).size());
    w_part = std::max(w_part, t.partition.empty() ? std::size_t{9} : t.partition.size());
    w_dir = std::max(w_dir, t.direction.size());
  }
  auto cell = [](std::string& out, std::string_view text, std::size_t width) {
    out += text;
    out.append(width - text.size() + 2, ' ');
  };
  std::string out;
  cell(out, "topic", w_name);
  cell(out, "type", w_type);
  cell(out, "profile", w_prof);
  cell(out, "partition", w_part);
  cell(out, "direction", w_dir);
  out += "rate\n";
  for (const TopicInfo& t : kTopics) {
    cell(out, t.name, w_name);
    cell(out, t.type, w_type);
    cell(out, ProfileName(t.profile), w_prof);
    cell(out, t.partition.empty() ? std::string_view("(default)") : t.partition, w_part);
    cell(out, t.direction, w_dir);
    out += t.rate;
    out += '\n';
  }
  return out;
}

}  // namespace shoal::dds
