// SPDX-License-Identifier: Apache-2.0
#pragma once
// Cyclone DDS configurations used by shoal.

namespace shoal::dds {

/// Keeps all traffic on the loopback interface with multicast discovery
/// (docs/dds-notes.md: multicast="true" keeps multicast working on lo, so there is
/// no participant-index limit of 9 processes per host). For tests and
/// single-host runs; keep deploy/cyclonedds-loopback.xml identical to it.
/// Pass it to Participant(domain_id, kLoopbackConfig) or put it in
/// CYCLONEDDS_URI.
inline constexpr const char* kLoopbackConfig =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces>"
    "<NetworkInterface address=\"127.0.0.1\" multicast=\"true\"/>"
    "</Interfaces><AllowMulticast>spdp</AllowMulticast></General></Domain></CycloneDDS>";

}  // namespace shoal::dds
