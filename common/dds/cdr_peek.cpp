// SPDX-License-Identifier: Apache-2.0
#include "dds/cdr_peek.hpp"

namespace shoal::dds {
namespace {

template <typename T>
T Read(std::span<const std::byte> p, std::size_t at, bool little) noexcept {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    const auto b = static_cast<std::uint64_t>(p[at + i]);
    v |= little ? b << (8 * i) : b << (8 * (sizeof(T) - 1 - i));
  }
  return static_cast<T>(v);
}

}  // namespace

std::optional<CdrHead> PeekDroneHead(std::span<const std::byte> cdr) noexcept {
  if (cdr.size() < 4 || cdr[0] != std::byte{0}) return std::nullopt;
  const auto id = static_cast<unsigned>(cdr[1]);
  const bool little = (id & 1) != 0;
  std::size_t align8 = 0;  // where 8-byte fields align, relative to the payload
  if (id == 0x00 || id == 0x01) {
    align8 = 8;  // XCDR1
  } else if (id == 0x06 || id == 0x07) {
    align8 = 4;  // XCDR2
  } else {
    return std::nullopt;
  }
  const std::span<const std::byte> payload = cdr.subspan(4);
  const std::size_t run = (4 + align8 - 1) / align8 * align8;  // after the int32
  if (payload.size() < run + 24) return std::nullopt;
  CdrHead h;
  h.drone_id = Read<std::int32_t>(payload, 0, little);
  h.run_id = Read<std::uint64_t>(payload, run, little);
  h.step = Read<std::uint64_t>(payload, run + 8, little);
  h.stamp_ns = Read<std::int64_t>(payload, run + 16, little);
  return h;
}

}  // namespace shoal::dds
