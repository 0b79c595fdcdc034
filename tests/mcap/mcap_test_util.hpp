// SPDX-License-Identifier: Apache-2.0
#pragma once
// Helpers of the MCAP tests: temporary files, file bytes, payloads.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace shoal::mcap::test {

/// A path in the temporary directory, unique to this process and `tag`;
/// removed on destruction.
class TempFile {
 public:
  explicit TempFile(const std::string& tag)
      : path_(std::filesystem::temp_directory_path() /
              ("shoal-mcap-" + std::to_string(::getpid()) + "-" + tag + ".mcap")) {
    std::filesystem::remove(path_);
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

inline std::vector<std::byte> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto* b = reinterpret_cast<const std::byte*>(s.data());
  return {b, b + s.size()};
}

/// Writes a new file at `path` (removing the old one first: ext4 flushes a
/// file truncated over, which made the many cuts of a test take seconds).
inline void WriteFile(const std::string& path, std::span<const std::byte> bytes) {
  std::filesystem::remove(path);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

inline std::span<const std::byte> AsBytes(std::string_view s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

inline std::string AsString(std::span<const std::byte> b) {
  return {reinterpret_cast<const char*>(b.data()), b.size()};
}

/// Where `needle` first occurs in `hay` (npos when nowhere).
inline std::size_t Find(std::span<const std::byte> hay, std::string_view needle) {
  const std::string h = AsString(hay);
  return h.find(needle);
}

/// The little-endian integer of `bytes` bytes at `at`.
inline std::uint64_t Le(std::span<const std::byte> b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    v |= std::to_integer<std::uint64_t>(b[at + static_cast<std::size_t>(i)]) << (8 * i);
  }
  return v;
}

/// A record of a whole file as the file lays it out (not through the reader).
struct TopRecord {
  std::size_t offset;
  std::uint8_t opcode;
  std::uint64_t length;  // of the content
  std::size_t end() const { return offset + 9 + length; }
};

/// Every record of a whole file from the header through the footer.
inline std::vector<TopRecord> Records(std::span<const std::byte> file) {
  std::vector<TopRecord> out;
  for (std::size_t at = 8; at + 9 <= file.size();) {
    out.push_back({at, static_cast<std::uint8_t>(file[at]), Le(file, at + 1, 8)});
    if (out.back().opcode == 0x02) break;  // the footer
    at = out.back().end();
  }
  return out;
}

/// The messages of the chunk at `i` in `records`: the entries of the
/// MessageIndex records after it.
inline std::uint64_t IndexedMessages(std::span<const std::byte> file,
                                     const std::vector<TopRecord>& records, std::size_t i) {
  std::uint64_t n = 0;
  for (std::size_t j = i + 1; j < records.size() && records[j].opcode == 0x07; ++j) {
    n += Le(file, records[j].offset + 9 + 2, 4) / 16;  // Array<Tuple<u64, u64>> byte length
  }
  return n;
}

}  // namespace shoal::mcap::test
