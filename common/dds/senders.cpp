#include "dds/senders.hpp"

#include <charconv>
#include <cstring>
#include <string_view>

namespace shoal::dds {
namespace {

/// The id of a partition "drone/<id>", or -1.
int DronePartitionId(std::string_view name) {
  constexpr std::string_view kPrefix = "drone/";
  if (name.substr(0, kPrefix.size()) != kPrefix) return -1;
  const std::string_view digits = name.substr(kPrefix.size());
  int id = -1;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty()) return -1;
  return id;
}

}  // namespace

int DroneSenders::DroneOf(dds_instance_handle_t publication) {
  if (const auto it = ids_.find(publication); it != ids_.end()) return it->second;
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader_, publication);
  if (ep == nullptr) return -1;  // not (or no longer) matched: not cached
  int id = -1;
  uint32_t n = 0;
  char** names = nullptr;
  if (ep->qos != nullptr && dds_qget_partition(ep->qos, &n, &names)) {
    for (uint32_t k = 0; k < n; ++k) {
      const int here = DronePartitionId(names[k]);
      id = (k == 0) ? here : (here == id ? id : -1);
      dds_free(names[k]);
    }
    dds_free(names);
  }
  dds_builtintopic_free_endpoint(ep);
  ids_.emplace(publication, id);
  return id;
}

}  // namespace shoal::dds
