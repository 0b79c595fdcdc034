// SPDX-License-Identifier: Apache-2.0
#pragma once
// The MCAP container format (https://mcap.dev/spec, major version 0) as shoal
// writes and reads it: the opcodes, the magic, the error type and the records
// a reader hands out.
//
// A file is
//   <magic> <Header> <data section> <DataEnd> <summary section>
//   <summary offset section> <Footer> <magic>
// and every record is <opcode u8> <content length u64> <content>; integers
// are little-endian, a String is <u32 byte length><UTF-8 bytes>, a Map is
// <u32 byte length><key><value>..., a Timestamp is u64 nanoseconds (shoal: the
// run clock). CRCs are CRC-32 (zlib's, the IEEE polynomial); 0 means "not
// computed".

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>

namespace shoal::mcap {

/// Every error of the writer and the reader: the message names the file and,
/// for the reader, the byte offset of the record at fault
/// ("run.mcap: offset 1234: chunk CRC mismatch ...").
class McapError : public std::runtime_error {
 public:
  using runtime_error::runtime_error;
};

enum class Compression { kNone, kZstd };

/// Record opcodes. 0x01-0x7F are the specification's, 0x80-0xFF private;
/// 0x00 is not a valid opcode.
enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// 0x89 "MCAP" '0' "\r\n": at both ends of the file ('0' is the major version).
inline constexpr std::array<std::byte, 8> kMagic = {std::byte{0x89}, std::byte{'M'}, std::byte{'C'},
                                                    std::byte{'A'},  std::byte{'P'}, std::byte{'0'},
                                                    std::byte{'\r'}, std::byte{'\n'}};

/// Opcode and content length in front of every record [bytes].
inline constexpr std::size_t kRecordHeaderBytes = 1 + 8;
/// The Footer record: summary_start u64, summary_offset_start u64, summary_crc u32.
inline constexpr std::size_t kFooterContentBytes = 8 + 8 + 4;
/// The fixed part of a Message record's content: channel_id u16, sequence u32,
/// log_time u64, publish_time u64; the data follows to the end of the record.
inline constexpr std::size_t kMessagePrefixBytes = 2 + 4 + 8 + 8;
/// The names of the Chunk record's `compression` field.
inline constexpr const char* kCompressionZstd = "zstd";
inline constexpr const char* kCompressionNone = "";

/// A Schema record (id >= 1; 0 means "no schema" in a channel).
struct SchemaRecord {
  std::uint16_t id = 0;
  std::string name, encoding;
  std::string data;
};

/// A Channel record (ids from 0).
struct ChannelRecord {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

/// An Attachment record: a file carried beside the messages.
struct AttachmentRecord {
  std::uint64_t log_time = 0, create_time = 0;
  std::string name, media_type;
  std::string data;
};

/// A Metadata record: named key-value pairs.
struct MetadataRecord {
  std::string name;
  std::map<std::string, std::string> values;
};

/// The Statistics record of the summary section.
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_time = 0, message_end_time = 0;  // 0 when there is no message
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

}  // namespace shoal::mcap
