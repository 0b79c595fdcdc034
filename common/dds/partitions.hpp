// SPDX-License-Identifier: Apache-2.0
#pragma once
// Partition names.
//
// Each drone's topics (Measurement, ThrustCommand, AcousticOut, DroneTelemetry,
// DroneStatus) live in the partition "drone/<id>". Partitions are matched at
// discovery, so a drone's Measurement reader in "drone/2" never receives a
// sample written in "drone/3" (nothing is even sent to it): a drone never
// sees another drone's measurement (docs/topics.md). The plant publishes with one
// Publisher per drone partition and reads every drone's commands through one
// Subscriber in kAllDronesPartition; the supervisor reads telemetry and
// status the same way. Both check each sample's drone_id against its writer's
// partition (DroneSenders), and DDS Security's permissions let drone N write
// only in "drone/N": no drone can speak for another. Other topics use the
// default partition "".

#include <string>

namespace shoal::dds {

/// Wildcard partition matching every "drone/<id>" (for the plant's subscriber).
inline constexpr const char* kAllDronesPartition = "drone/*";

/// "drone/<id>", the partition of drone `drone_id`'s private topics.
inline std::string DronePartition(int drone_id) { return "drone/" + std::to_string(drone_id); }

}  // namespace shoal::dds
