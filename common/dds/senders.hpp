// SPDX-License-Identifier: Apache-2.0
#pragma once
// Which drone wrote a sample, from the writer's partition.
//
// A drone's writers publish only in its partition "drone/<id>" (and with DDS
// Security its permissions allow it no other), but a reader subscribed to
// "drone/*" cannot tell from a sample which partition it came through: a
// drone could write a sample carrying another drone's id. DroneSenders looks
// up the partition of the sample's writer (its publication handle, from the
// sample info) among the reader's matched publications, so the reader can
// reject any sample whose drone_id is not its writer's.
//
// Writers are learnt when they match (Poll, before each take) and on first
// sight, and remembered after they leave: the last sample of a writer that
// has gone (a drone's DONE status, read after it exited) still has a known
// sender.

#include <dds/dds.h>

#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>

namespace shoal::dds {

class DroneSenders {
 public:
  /// DroneOf: the writer is not (or no longer) known to the reader.
  static constexpr int kUnknownWriter = std::numeric_limits<int>::min();
  /// DroneOf: the writer publishes in no drone partition, or in several.
  static constexpr int kNoDronePartition = kUnknownWriter + 1;

  /// `reader`: a reader in the partition "drone/*".
  explicit DroneSenders(dds_entity_t reader) : reader_(reader) { ids_.reserve(64); }

  /// Learns the writers matched since the last call (cheap when none are new:
  /// one status read). Call before taking samples.
  void Poll();

  /// The drone id of the one partition "drone/<id>" the writer of
  /// `publication` publishes in, or kNoDronePartition, or kUnknownWriter.
  int DroneOf(dds_instance_handle_t publication);

 private:
  int Learn(dds_instance_handle_t publication);

  dds_entity_t reader_;
  std::uint32_t matched_total_ = 0;  // total_count of the last Poll
  std::unordered_map<dds_instance_handle_t, int> ids_;
};

/// "drone 2's partition", "no single drone partition" or "a writer no longer
/// known", for messages.
std::string SenderText(int sender);

}  // namespace shoal::dds
