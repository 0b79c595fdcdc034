// SPDX-License-Identifier: Apache-2.0
#pragma once
// An MCAP writer (mcap_format.hpp) for run recordings: messages on a few
// channels, in time order, many of them small.
//
// What it writes, in file order:
//   magic, Header (profile, library)
//   data section:
//     Schema and Channel records, each when it is added (so before any
//       message that refers to it), outside the chunks;
//     Chunk records: the Message records in arrival order, the chunk closed
//       once its records reach WriterOptions::chunk_size uncompressed bytes
//       (and at Close), compressed as a whole (zstd, or stored), with the
//       CRC-32 of its uncompressed records;
//     after each chunk, one MessageIndex record per channel with messages in
//       it (log_time and offset in the uncompressed records of each message);
//     Attachment records (with their CRC) and Metadata records, where they
//       are written (never inside a chunk);
//     DataEnd, with the CRC-32 of every byte before it;
//   summary section, grouped by opcode: every Schema, every Channel, one
//     Statistics (counts, first and last log_time, messages per channel), a
//     ChunkIndex per chunk (with its message index offsets and length), an
//     AttachmentIndex per attachment, a MetadataIndex per metadata record;
//   summary offset section: one SummaryOffset per group above;
//   Footer (summary_start, summary_offset_start, summary_crc: the CRC-32 from
//     the summary's start through summary_offset_start), magic.
//
// Write() allocates nothing once the chunk buffer and the per-channel index
// buffers have grown to their chunk's size: the buffers are reused from one
// chunk to the next. Errors throw McapError naming the file.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "mcap/mcap_format.hpp"

namespace shoal::mcap {

struct WriterOptions {
  std::string profile;            // header profile ("" for shoal)
  std::string library = "shoal";  // header library
  Compression compression = Compression::kZstd;
  std::uint64_t chunk_size = 1 << 20;  // uncompressed bytes per chunk before it is closed
  int zstd_level = 3;
};

class Writer {
 public:
  /// Creates (truncates) `path` and writes the magic and the header; throws
  /// McapError naming the path when it cannot, or when chunk_size is 0.
  explicit Writer(const std::string& path, WriterOptions options = {});
  /// Close(), swallowing its errors (and logging nothing).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// A schema; ids count from 1.
  std::uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data);
  /// A channel on `schema_id` (0: no schema; another unknown id is an
  /// McapError naming it); ids count from 0.
  std::uint16_t AddChannel(std::uint16_t schema_id, std::string_view topic,
                           std::string_view message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// One message into the open chunk (an unknown channel is an McapError
  /// naming it). Times are nanoseconds; publish_time is log_time when the
  /// source has no other.
  void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::span<const std::byte> data);
  void Attach(std::string_view name, std::string_view media_type, std::span<const std::byte> data,
              std::uint64_t log_time_ns, std::uint64_t create_time_ns);
  void AddMetadata(std::string_view name, const std::map<std::string, std::string>& values);

  /// Closes the open chunk and writes DataEnd, the summary, the summary
  /// offsets, the footer and the magic. Idempotent; throws McapError on an
  /// I/O error (the file is closed all the same). Any call but Close after
  /// it is an McapError.
  void Close();

  std::uint64_t messages() const;  // written so far
  std::uint64_t chunks() const;    // chunks written to the file so far

 private:
  class State;
  std::unique_ptr<State> state_;
};

}  // namespace shoal::mcap
