// SPDX-License-Identifier: Apache-2.0
#pragma once
// The leading fields of a serialized sample, read without decoding it.
//
// Measurement, ThrustCommand and AcousticOut are @final and begin alike:
//   long drone_id; unsigned long long run_id; unsigned long long step; long long stamp_ns;
// A recorder needs only these of them (to name the channel and stamp the
// message): reading them from the CDR bytes spares a full decode of the
// largest samples of every step.
//
// The bytes are the 4-byte encapsulation header (its second byte's low bit:
// little endian), then the payload, aligned from the payload's start: to 8
// bytes for the 8-byte fields in plain CDR (XCDR1, ids 0x0000/0x0001), to 4
// in XCDR2 (ids 0x0006/0x0007, a @final type has no DHEADER).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace shoal::dds {

struct CdrHead {
  std::int32_t drone_id = 0;
  std::uint64_t run_id = 0;
  std::uint64_t step = 0;
  std::int64_t stamp_ns = 0;
};

/// The head of a sample of one of those types; nothing when the bytes are
/// too short or the encapsulation is not plain CDR or XCDR2.
std::optional<CdrHead> PeekDroneHead(std::span<const std::byte> cdr) noexcept;

}  // namespace shoal::dds
