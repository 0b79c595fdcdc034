// SPDX-License-Identifier: Apache-2.0
#include "dds/senders.hpp"

#include <array>
#include <charconv>
#include <string_view>

namespace shoal::dds {
namespace {

/// The id of a partition "drone/<id>", or kNoDronePartition.
int DronePartitionId(std::string_view name) {
  constexpr std::string_view kPrefix = "drone/";
  if (name.substr(0, kPrefix.size()) != kPrefix) return DroneSenders::kNoDronePartition;
  const std::string_view digits = name.substr(kPrefix.size());
  int id = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || id < 0) {
    return DroneSenders::kNoDronePartition;
  }
  return id;
}

}  // namespace

void DroneSenders::Poll() {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader_, &st) != DDS_RETCODE_OK) return;
  if (st.total_count == matched_total_) return;
  matched_total_ = st.total_count;
  std::array<dds_instance_handle_t, 256> handles{};
  const dds_return_t n = dds_get_matched_publications(reader_, handles.data(), handles.size());
  for (dds_return_t k = 0; k < n && k < static_cast<dds_return_t>(handles.size()); ++k) {
    if (ids_.find(handles[static_cast<std::size_t>(k)]) == ids_.end()) {
      Learn(handles[static_cast<std::size_t>(k)]);
    }
  }
}

int DroneSenders::DroneOf(dds_instance_handle_t publication) {
  if (const auto it = ids_.find(publication); it != ids_.end()) return it->second;
  return Learn(publication);
}

int DroneSenders::Learn(dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader_, publication);
  if (ep == nullptr) return kUnknownWriter;  // not (or no longer) matched: not remembered
  int id = kNoDronePartition;
  uint32_t n = 0;
  char** names = nullptr;
  if (ep->qos != nullptr && dds_qget_partition(ep->qos, &n, &names)) {
    for (uint32_t k = 0; k < n; ++k) {
      const int here = DronePartitionId(names[k]);
      id = (k == 0 || here == id) ? here : kNoDronePartition;
      dds_free(names[k]);
    }
    dds_free(names);
  }
  dds_builtintopic_free_endpoint(ep);
  ids_.emplace(publication, id);
  return id;
}

std::string SenderText(int sender) {
  if (sender == DroneSenders::kUnknownWriter) return "a writer no longer known";
  if (sender == DroneSenders::kNoDronePartition) return "no single drone partition";
  return "drone " + std::to_string(sender) + "'s partition";
}

}  // namespace shoal::dds
