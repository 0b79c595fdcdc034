// SPDX-License-Identifier: Apache-2.0
#pragma once
// Little-endian fields into and out of byte buffers, as the MCAP records lay
// them out (mcap_format.hpp): the writer's ByteWriter, the reader's
// ByteCursor, and the CRC-32 both check with.

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mcap/mcap_format.hpp"

namespace shoal::mcap {

using Bytes = std::vector<std::byte>;

/// CRC-32 (IEEE polynomial, zlib's crc32) of `data`, continuing from `crc`
/// (0 to start a new one).
std::uint32_t Crc32(std::span<const std::byte> data, std::uint32_t crc = 0);

/// Appends fields to a buffer; allocates only when the buffer must grow.
class ByteWriter {
 public:
  explicit ByteWriter(Bytes& out) : out_(out) {}

  void U8(std::uint8_t v) { out_.push_back(std::byte{v}); }
  void U16(std::uint16_t v) { Le(v, 2); }
  void U32(std::uint32_t v) { Le(v, 4); }
  void U64(std::uint64_t v) { Le(v, 8); }
  void Raw(std::span<const std::byte> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  /// <u32 length><bytes>; throws McapError past 4 GiB.
  void String(std::string_view s);
  /// Map<string, string>: <u32 byte length> then key, value, ... in key order.
  void StringMap(const std::map<std::string, std::string>& m);

  /// Opens a record: its opcode and a content length that EndRecord fills
  /// in. Returns where the record starts in the buffer.
  std::size_t BeginRecord(Opcode op);
  void EndRecord(std::size_t record_start);
  /// Opens a u32 byte length (of a Map or Array) that EndU32 fills in.
  std::size_t BeginU32();
  void EndU32(std::size_t at);

 private:
  void Le(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<std::byte>(v >> (8 * i)));
  }
  void Patch(std::size_t at, std::uint64_t v, int bytes);

  Bytes& out_;
};

/// Reads fields from a span. Reading past its end yields zeros (empty
/// strings) and clears ok() for good, so a record is parsed in one go and
/// checked once.
class ByteCursor {
 public:
  explicit ByteCursor(std::span<const std::byte> data) : data_(data) {}

  std::uint8_t U8() { return static_cast<std::uint8_t>(Le(1)); }
  std::uint16_t U16() { return static_cast<std::uint16_t>(Le(2)); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(Le(4)); }
  std::uint64_t U64() { return Le(8); }
  /// The next n bytes (empty, and !ok(), when fewer remain).
  std::span<const std::byte> Raw(std::uint64_t n);
  /// A String (<u32 length><bytes>).
  std::string String();
  /// A Map<string, string> (replaces `out`).
  void StringMap(std::map<std::string, std::string>& out);

  bool ok() const { return ok_; }
  std::size_t offset() const { return at_; }
  std::size_t remaining() const { return data_.size() - at_; }

 private:
  std::uint64_t Le(int bytes);

  std::span<const std::byte> data_;
  std::size_t at_ = 0;
  bool ok_ = true;
};

}  // namespace shoal::mcap
