#pragma once
// Which drone wrote a sample, from the writer's partition.
//
// A drone's writers publish only in its partition "drone/<id>" (and with DDS
// Security its permissions allow it no other), but a reader subscribed to
// "drone/*" cannot tell from a sample which partition it came through: a
// drone could write a sample carrying another drone's id. DroneSenders looks
// up the partition of the sample's writer (its publication handle, from the
// sample info) among the reader's matched publications, once per writer, so
// the reader can reject any sample whose drone_id is not its writer's.

#include <dds/dds.h>

#include <unordered_map>

namespace shoal::dds {

class DroneSenders {
 public:
  /// `reader`: a reader in the partition "drone/*".
  explicit DroneSenders(dds_entity_t reader) : reader_(reader) { ids_.reserve(64); }

  /// The drone id of the one partition "drone/<id>" the writer of
  /// `publication` publishes in; -1 if the writer is unknown to the reader or
  /// publishes in no drone partition or in several.
  int DroneOf(dds_instance_handle_t publication);

 private:
  dds_entity_t reader_;
  std::unordered_map<dds_instance_handle_t, int> ids_;
};

}  // namespace shoal::dds
