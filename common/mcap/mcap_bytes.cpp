// SPDX-License-Identifier: Apache-2.0
#include "mcap/mcap_bytes.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <limits>

namespace shoal::mcap {

std::uint32_t Crc32(std::span<const std::byte> data, std::uint32_t crc) {
  // crc32_z takes a size_t length: no 4 GiB limit.
  return static_cast<std::uint32_t>(
      crc32_z(crc, reinterpret_cast<const Bytef*>(data.data()), data.size()));
}

void ByteWriter::String(std::string_view s) {
  if (s.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw McapError(
        fmt::format("a string of {} bytes is over the 4 GiB an MCAP String holds", s.size()));
  }
  U32(static_cast<std::uint32_t>(s.size()));
  Raw(std::as_bytes(std::span(s.data(), s.size())));
}

void ByteWriter::StringMap(const std::map<std::string, std::string>& m) {
  const std::size_t at = BeginU32();
  for (const auto& [key, value] : m) {
    String(key);
    String(value);
  }
  EndU32(at);
}

std::size_t ByteWriter::BeginRecord(Opcode op) {
  const std::size_t at = out_.size();
  U8(static_cast<std::uint8_t>(op));
  U64(0);
  return at;
}

void ByteWriter::EndRecord(std::size_t record_start) {
  Patch(record_start + 1, out_.size() - record_start - kRecordHeaderBytes, 8);
}

std::size_t ByteWriter::BeginU32() {
  const std::size_t at = out_.size();
  U32(0);
  return at;
}

void ByteWriter::EndU32(std::size_t at) {
  const std::size_t length = out_.size() - at - 4;
  if (length > std::numeric_limits<std::uint32_t>::max()) {
    throw McapError(
        fmt::format("a map of {} bytes is over the 4 GiB its u32 length holds", length));
  }
  Patch(at, length, 4);
}

void ByteWriter::Patch(std::size_t at, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    out_[at + static_cast<std::size_t>(i)] = static_cast<std::byte>(v >> (8 * i));
  }
}

std::span<const std::byte> ByteCursor::Raw(std::uint64_t n) {
  if (!ok_ || n > remaining()) {
    ok_ = false;
    return {};
  }
  const auto out = data_.subspan(at_, static_cast<std::size_t>(n));
  at_ += static_cast<std::size_t>(n);
  return out;
}

std::string ByteCursor::String() {
  const std::uint32_t n = U32();
  const auto bytes = Raw(n);
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

void ByteCursor::StringMap(std::map<std::string, std::string>& out) {
  out.clear();
  ByteCursor entries(Raw(U32()));
  while (ok_ && entries.ok() && entries.remaining() > 0) {
    std::string key = entries.String();
    out.insert_or_assign(std::move(key), entries.String());
  }
  if (!entries.ok()) ok_ = false;
}

std::uint64_t ByteCursor::Le(int bytes) {
  const auto b = Raw(static_cast<std::uint64_t>(bytes));
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < b.size(); ++i) v |= std::to_integer<std::uint64_t>(b[i]) << (8 * i);
  return v;
}

}  // namespace shoal::mcap
