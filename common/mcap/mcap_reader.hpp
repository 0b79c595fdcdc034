// SPDX-License-Identifier: Apache-2.0
#pragma once
// An MCAP reader (mcap_format.hpp) for replaying a run: the data section
// read linearly, messages in file order, one chunk decompressed at a time.
//
// What it checks, each failure an McapError "<path>: offset N: <what>" with N
// the offset of the record at fault (for a record inside a chunk, the chunk's
// offset and the record's place in it):
//   - the magic at the start, and the header record right after it;
//   - the end of the file: the closing magic and the footer before it. A file
//     without them is truncated; it is still read up to the cut (below). With
//     a summary, its CRC is checked and its Statistics record kept;
//   - every record's length against the end of the file (and of its chunk);
//   - chunks: the compression ("zstd" or none; another is named), the size
//     they decompress to, the CRC-32 of their records;
//   - attachments' CRCs, the data section's CRC (at DataEnd), that the footer's
//     summary starts right after DataEnd;
//   - that a channel's schema, and a message's channel, came before it.
// Records of unknown opcode are skipped, as the specification says; opcode 0
// is an error.
//
// A truncated file (a recorder killed while writing): Next() yields every
// whole message before the cut, then throws "offset N: truncated: ..." with
// the offset of the record the file ends in (or the end of the file). That
// includes the whole messages of a chunk the cut falls in: its records as
// far as they are there (stored chunk), or as far as zstd decodes the
// compressed bytes that are there; such a chunk's CRC cannot be checked.
// Every Next() after an error throws it again.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mcap/mcap_format.hpp"

namespace shoal::mcap {

/// One message; `data` points into the reader's buffer, valid until the next
/// Next().
struct MessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::span<const std::byte> data;
};

class Reader {
 public:
  /// Opens `path`, checks the leading magic and reads the header, then the
  /// footer and summary when the file has them; throws McapError
  /// "<path>: offset N: <what>".
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// The next message in file order; false at the data end record. Throws
  /// McapError naming the offset on a truncated or corrupt file.
  bool Next(MessageView& out);

  /// Schemas and channels met so far (they precede their messages).
  const std::map<std::uint16_t, SchemaRecord>& schemas() const;
  const std::map<std::uint16_t, ChannelRecord>& channels() const;
  /// Attachments and metadata met so far (all of them once Next() returned
  /// false).
  const std::vector<AttachmentRecord>& attachments() const;
  const std::vector<MetadataRecord>& metadata() const;

  const std::string& profile() const;
  const std::string& library() const;
  /// True when the file ends with a footer and the closing magic.
  bool complete() const;
  /// The summary's Statistics record (none when the file is truncated or has
  /// no summary).
  const std::optional<Statistics>& statistics() const;

 private:
  class State;
  std::unique_ptr<State> state_;
};

}  // namespace shoal::mcap
