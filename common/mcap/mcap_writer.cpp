// SPDX-License-Identifier: Apache-2.0
#include "mcap/mcap_writer.hpp"

#include <fmt/format.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "mcap/mcap_bytes.hpp"

namespace shoal::mcap {
namespace {

// The most ids a u16 holds: schemas count from 1, channels from 0.
constexpr std::size_t kMaxSchemas = std::numeric_limits<std::uint16_t>::max();
constexpr std::size_t kMaxChannels = kMaxSchemas + 1;
// The chunk buffer is reserved up to this much at start [bytes] (it grows
// beyond when chunk_size asks for more).
constexpr std::uint64_t kMaxReserve = 64u << 20;

struct ChunkIndexEntry {
  std::uint64_t start_time = 0, end_time = 0;
  std::uint64_t offset = 0, length = 0;  // of the Chunk record, header included
  std::vector<std::pair<std::uint16_t, std::uint64_t>> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

struct AttachmentIndexEntry {
  std::uint64_t offset = 0, length = 0, log_time = 0, create_time = 0, data_size = 0;
  std::string name, media_type;
};

struct MetadataIndexEntry {
  std::uint64_t offset = 0, length = 0;
  std::string name;
};

/// A channel: its record, its messages in the open chunk (log_time and
/// offset in the chunk's uncompressed records) and its count in the file.
struct ChannelState {
  ChannelRecord record;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> in_chunk;
  std::uint64_t messages = 0;
};

/// The first and last log_time of a run of messages.
struct TimeSpan {
  std::uint64_t count = 0, start = 0, end = 0;
  void Add(std::uint64_t t) {
    start = count == 0 ? t : std::min(start, t);
    end = count == 0 ? t : std::max(end, t);
    ++count;
  }
};

const char* CompressionName(Compression c) {
  return c == Compression::kZstd ? kCompressionZstd : kCompressionNone;
}

void AppendSchema(ByteWriter& w, const SchemaRecord& s) {
  const std::size_t at = w.BeginRecord(Opcode::kSchema);
  w.U16(s.id);
  w.String(s.name);
  w.String(s.encoding);
  w.String(s.data);  // uint32 length-prefixed bytes: the String layout
  w.EndRecord(at);
}

void AppendChannel(ByteWriter& w, const ChannelRecord& c) {
  const std::size_t at = w.BeginRecord(Opcode::kChannel);
  w.U16(c.id);
  w.U16(c.schema_id);
  w.String(c.topic);
  w.String(c.message_encoding);
  w.StringMap(c.metadata);
  w.EndRecord(at);
}

void AppendChunkIndex(ByteWriter& w, const ChunkIndexEntry& e, const char* compression) {
  const std::size_t at = w.BeginRecord(Opcode::kChunkIndex);
  w.U64(e.start_time);
  w.U64(e.end_time);
  w.U64(e.offset);
  w.U64(e.length);
  const std::size_t map = w.BeginU32();
  for (const auto& [channel, offset] : e.message_index_offsets) {
    w.U16(channel);
    w.U64(offset);
  }
  w.EndU32(map);
  w.U64(e.message_index_length);
  w.String(compression);
  w.U64(e.compressed_size);
  w.U64(e.uncompressed_size);
  w.EndRecord(at);
}

void AppendAttachmentIndex(ByteWriter& w, const AttachmentIndexEntry& e) {
  const std::size_t at = w.BeginRecord(Opcode::kAttachmentIndex);
  w.U64(e.offset);
  w.U64(e.length);
  w.U64(e.log_time);
  w.U64(e.create_time);
  w.U64(e.data_size);
  w.String(e.name);
  w.String(e.media_type);
  w.EndRecord(at);
}

void AppendMetadataIndex(ByteWriter& w, const MetadataIndexEntry& e) {
  const std::size_t at = w.BeginRecord(Opcode::kMetadataIndex);
  w.U64(e.offset);
  w.U64(e.length);
  w.String(e.name);
  w.EndRecord(at);
}

}  // namespace

class Writer::State {
 public:
  State(std::string path, WriterOptions options);
  ~State();
  State(const State&) = delete;
  State& operator=(const State&) = delete;

  std::uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data);
  std::uint16_t AddChannel(std::uint16_t schema_id, std::string_view topic,
                           std::string_view message_encoding,
                           const std::map<std::string, std::string>& metadata);
  void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, std::span<const std::byte> data);
  void Attach(std::string_view name, std::string_view media_type, std::span<const std::byte> data,
              std::uint64_t log_time, std::uint64_t create_time);
  void AddMetadata(std::string_view name, const std::map<std::string, std::string>& values);
  void Close();

  std::uint64_t messages() const { return messages_.count; }
  std::uint64_t chunks() const { return chunk_index_.size(); }

 private:
  void CheckOpen() const;
  void WriteOut(std::span<const std::byte> bytes);
  void CloseChunk();
  void WriteMessageIndexes(ChunkIndexEntry& chunk);
  void WriteDataEnd();
  void WriteSummary();
  void AppendStatistics(ByteWriter& w) const;

  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  ZSTD_CCtx* zstd_ = nullptr;
  bool closed_ = false;
  std::uint64_t offset_ = 0;     // bytes written so far
  std::uint32_t data_crc_ = 0;   // CRC-32 of the data section so far
  bool in_data_section_ = true;  // until DataEnd

  std::vector<SchemaRecord> schemas_;   // id = index + 1
  std::vector<ChannelState> channels_;  // id = index
  Bytes chunk_;                         // the open chunk's uncompressed records
  Bytes compressed_;                    // its compressed form when closed
  Bytes record_;                        // the records written outside chunks, one call at a time
  TimeSpan chunk_messages_, messages_;
  std::vector<ChunkIndexEntry> chunk_index_;
  std::vector<AttachmentIndexEntry> attachment_index_;
  std::vector<MetadataIndexEntry> metadata_index_;
};

Writer::State::State(std::string path, WriterOptions options)
    : path_(std::move(path)), options_(std::move(options)) {
  if (options_.chunk_size == 0) throw McapError(path_ + ": chunk_size must be above 0");
  if (options_.compression == Compression::kZstd) {
    if (options_.zstd_level < ZSTD_minCLevel() || options_.zstd_level > ZSTD_maxCLevel()) {
      throw McapError(fmt::format("{}: zstd level {} is outside {}..{}", path_, options_.zstd_level,
                                  ZSTD_minCLevel(), ZSTD_maxCLevel()));
    }
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) throw McapError(path_ + ": cannot create a zstd context");
  }
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) {
    const int err = errno;
    ZSTD_freeCCtx(zstd_);
    throw McapError(fmt::format("{}: cannot create: {}", path_, std::strerror(err)));
  }
  chunk_.reserve(std::min(options_.chunk_size, kMaxReserve));
  ByteWriter w(record_);
  w.Raw(kMagic);
  const std::size_t at = w.BeginRecord(Opcode::kHeader);
  w.String(options_.profile);
  w.String(options_.library);
  w.EndRecord(at);
  WriteOut(record_);
}

Writer::State::~State() {
  if (file_ != nullptr) std::fclose(file_);
  ZSTD_freeCCtx(zstd_);
}

void Writer::State::CheckOpen() const {
  if (closed_) throw McapError(path_ + ": the writer is closed");
}

void Writer::State::WriteOut(std::span<const std::byte> bytes) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw McapError(
        fmt::format("{}: offset {}: write failed: {}", path_, offset_, std::strerror(errno)));
  }
  if (in_data_section_) data_crc_ = Crc32(bytes, data_crc_);
  offset_ += bytes.size();
}

std::uint16_t Writer::State::AddSchema(std::string_view name, std::string_view encoding,
                                       std::string_view data) {
  CheckOpen();
  if (schemas_.size() >= kMaxSchemas) {
    throw McapError(
        fmt::format("{}: schema {}: a file holds at most {} schemas", path_, name, kMaxSchemas));
  }
  SchemaRecord s{static_cast<std::uint16_t>(schemas_.size() + 1), std::string(name),
                 std::string(encoding), std::string(data)};
  record_.clear();
  ByteWriter w(record_);
  AppendSchema(w, s);
  WriteOut(record_);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t Writer::State::AddChannel(std::uint16_t schema_id, std::string_view topic,
                                        std::string_view message_encoding,
                                        const std::map<std::string, std::string>& metadata) {
  CheckOpen();
  if (schema_id > schemas_.size()) {
    throw McapError(fmt::format("{}: channel {}: unknown schema id {} ({} schemas added)", path_,
                                topic, schema_id, schemas_.size()));
  }
  if (channels_.size() >= kMaxChannels) {
    throw McapError(fmt::format("{}: channel {}: a file holds at most {} channels", path_, topic,
                                kMaxChannels));
  }
  ChannelState c;
  c.record = {static_cast<std::uint16_t>(channels_.size()), schema_id, std::string(topic),
              std::string(message_encoding), metadata};
  record_.clear();
  ByteWriter w(record_);
  AppendChannel(w, c.record);
  WriteOut(record_);
  channels_.push_back(std::move(c));
  return channels_.back().record.id;
}

void Writer::State::Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                          std::uint64_t publish_time, std::span<const std::byte> data) {
  CheckOpen();
  if (channel_id >= channels_.size()) {
    throw McapError(fmt::format("{}: message on unknown channel id {} ({} channels added)", path_,
                                channel_id, channels_.size()));
  }
  ChannelState& channel = channels_[channel_id];
  channel.in_chunk.emplace_back(log_time, chunk_.size());
  ByteWriter w(chunk_);
  w.U8(static_cast<std::uint8_t>(Opcode::kMessage));
  w.U64(kMessagePrefixBytes + data.size());
  w.U16(channel_id);
  w.U32(sequence);
  w.U64(log_time);
  w.U64(publish_time);
  w.Raw(data);
  ++channel.messages;
  chunk_messages_.Add(log_time);
  messages_.Add(log_time);
  if (chunk_.size() >= options_.chunk_size) CloseChunk();
}

void Writer::State::CloseChunk() {
  if (chunk_messages_.count == 0) return;
  const std::uint32_t crc = Crc32(chunk_);
  std::span<const std::byte> records = chunk_;
  if (options_.compression == Compression::kZstd) {
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compressCCtx(zstd_, compressed_.data(), compressed_.size(),
                                            chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n) != 0) {
      throw McapError(fmt::format("{}: offset {}: zstd cannot compress a chunk: {}", path_, offset_,
                                  ZSTD_getErrorName(n)));
    }
    records = std::span<const std::byte>(compressed_.data(), n);
  }
  const std::string_view compression = CompressionName(options_.compression);
  ChunkIndexEntry e;
  e.start_time = chunk_messages_.start;
  e.end_time = chunk_messages_.end;
  e.offset = offset_;
  e.compressed_size = records.size();
  e.uncompressed_size = chunk_.size();
  record_.clear();
  ByteWriter w(record_);
  w.U8(static_cast<std::uint8_t>(Opcode::kChunk));
  w.U64(8 + 8 + 8 + 4 + 4 + compression.size() + 8 + records.size());
  w.U64(e.start_time);
  w.U64(e.end_time);
  w.U64(e.uncompressed_size);
  w.U32(crc);
  w.String(compression);
  w.U64(records.size());
  WriteOut(record_);
  WriteOut(records);
  e.length = offset_ - e.offset;
  WriteMessageIndexes(e);
  chunk_index_.push_back(std::move(e));
  chunk_.clear();
  chunk_messages_ = {};
}

void Writer::State::WriteMessageIndexes(ChunkIndexEntry& chunk) {
  record_.clear();
  ByteWriter w(record_);
  chunk.message_index_offsets.reserve(channels_.size());
  for (ChannelState& channel : channels_) {
    if (channel.in_chunk.empty()) continue;
    chunk.message_index_offsets.emplace_back(channel.record.id, offset_ + record_.size());
    const std::size_t at = w.BeginRecord(Opcode::kMessageIndex);
    w.U16(channel.record.id);
    const std::size_t array = w.BeginU32();  // Array<Tuple<Timestamp, uint64>>
    for (const auto& [log_time, offset] : channel.in_chunk) {
      w.U64(log_time);
      w.U64(offset);
    }
    w.EndU32(array);
    w.EndRecord(at);
    channel.in_chunk.clear();
  }
  WriteOut(record_);
  chunk.message_index_length = record_.size();
}

void Writer::State::Attach(std::string_view name, std::string_view media_type,
                           std::span<const std::byte> data, std::uint64_t log_time,
                           std::uint64_t create_time) {
  CheckOpen();
  record_.clear();
  ByteWriter w(record_);
  const std::size_t at = w.BeginRecord(Opcode::kAttachment);
  w.U64(log_time);
  w.U64(create_time);
  w.String(name);
  w.String(media_type);
  w.U64(data.size());
  w.Raw(data);
  // The CRC covers the record's content before it (not opcode and length).
  w.U32(Crc32(std::span<const std::byte>(record_).subspan(at + kRecordHeaderBytes)));
  w.EndRecord(at);
  const std::uint64_t offset = offset_;
  WriteOut(record_);
  attachment_index_.push_back({offset, record_.size(), log_time, create_time, data.size(),
                               std::string(name), std::string(media_type)});
}

void Writer::State::AddMetadata(std::string_view name,
                                const std::map<std::string, std::string>& values) {
  CheckOpen();
  record_.clear();
  ByteWriter w(record_);
  const std::size_t at = w.BeginRecord(Opcode::kMetadata);
  w.String(name);
  w.StringMap(values);
  w.EndRecord(at);
  const std::uint64_t offset = offset_;
  WriteOut(record_);
  metadata_index_.push_back({offset, record_.size(), std::string(name)});
}

void Writer::State::Close() {
  if (closed_) return;
  closed_ = true;
  try {
    CloseChunk();
    WriteDataEnd();
    WriteSummary();
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
  std::FILE* file = std::exchange(file_, nullptr);
  if (std::fclose(file) != 0) {
    throw McapError(fmt::format("{}: offset {}: cannot finish writing: {}", path_, offset_,
                                std::strerror(errno)));
  }
}

void Writer::State::WriteDataEnd() {
  record_.clear();
  ByteWriter w(record_);
  w.U8(static_cast<std::uint8_t>(Opcode::kDataEnd));
  w.U64(4);
  w.U32(data_crc_);  // every byte before this record
  in_data_section_ = false;
  WriteOut(record_);
}

void Writer::State::AppendStatistics(ByteWriter& w) const {
  const std::size_t at = w.BeginRecord(Opcode::kStatistics);
  w.U64(messages_.count);
  w.U16(static_cast<std::uint16_t>(schemas_.size()));
  w.U32(static_cast<std::uint32_t>(channels_.size()));
  w.U32(static_cast<std::uint32_t>(attachment_index_.size()));
  w.U32(static_cast<std::uint32_t>(metadata_index_.size()));
  w.U32(static_cast<std::uint32_t>(chunk_index_.size()));
  w.U64(messages_.start);
  w.U64(messages_.end);
  const std::size_t map = w.BeginU32();
  for (const ChannelState& c : channels_) {
    w.U16(c.record.id);
    w.U64(c.messages);
  }
  w.EndU32(map);
  w.EndRecord(at);
}

void Writer::State::WriteSummary() {
  const std::uint64_t summary_start = offset_;
  Bytes& s = record_;
  s.clear();
  ByteWriter w(s);
  struct Group {
    Opcode opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto group = [&](Opcode opcode, const auto& append) {
    const std::size_t from = s.size();
    append();
    if (s.size() > from) groups.push_back({opcode, summary_start + from, s.size() - from});
  };
  group(Opcode::kSchema, [&] {
    for (const SchemaRecord& schema : schemas_) AppendSchema(w, schema);
  });
  group(Opcode::kChannel, [&] {
    for (const ChannelState& c : channels_) AppendChannel(w, c.record);
  });
  group(Opcode::kStatistics, [&] { AppendStatistics(w); });  // after the channels, as required
  group(Opcode::kChunkIndex, [&] {
    for (const auto& e : chunk_index_)
      AppendChunkIndex(w, e, CompressionName(options_.compression));
  });
  group(Opcode::kAttachmentIndex, [&] {
    for (const auto& e : attachment_index_) AppendAttachmentIndex(w, e);
  });
  group(Opcode::kMetadataIndex, [&] {
    for (const auto& e : metadata_index_) AppendMetadataIndex(w, e);
  });
  const std::uint64_t summary_offset_start = summary_start + s.size();
  for (const Group& g : groups) {
    const std::size_t at = w.BeginRecord(Opcode::kSummaryOffset);
    w.U8(static_cast<std::uint8_t>(g.opcode));
    w.U64(g.start);
    w.U64(g.length);
    w.EndRecord(at);
  }
  w.U8(static_cast<std::uint8_t>(Opcode::kFooter));
  w.U64(kFooterContentBytes);
  w.U64(summary_start);
  w.U64(summary_offset_start);
  w.U32(Crc32(s));  // from the summary's start through summary_offset_start
  w.Raw(kMagic);
  WriteOut(s);
}

Writer::Writer(const std::string& path, WriterOptions options)
    : state_(std::make_unique<State>(path, std::move(options))) {}

Writer::~Writer() {
  try {
    state_->Close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
  }
}

std::uint16_t Writer::AddSchema(std::string_view name, std::string_view encoding,
                                std::string_view data) {
  return state_->AddSchema(name, encoding, data);
}

std::uint16_t Writer::AddChannel(std::uint16_t schema_id, std::string_view topic,
                                 std::string_view message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  return state_->AddChannel(schema_id, topic, message_encoding, metadata);
}

void Writer::Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, std::span<const std::byte> data) {
  state_->Write(channel_id, sequence, log_time_ns, publish_time_ns, data);
}

void Writer::Attach(std::string_view name, std::string_view media_type,
                    std::span<const std::byte> data, std::uint64_t log_time_ns,
                    std::uint64_t create_time_ns) {
  state_->Attach(name, media_type, data, log_time_ns, create_time_ns);
}

void Writer::AddMetadata(std::string_view name, const std::map<std::string, std::string>& values) {
  state_->AddMetadata(name, values);
}

void Writer::Close() { state_->Close(); }
std::uint64_t Writer::messages() const { return state_->messages(); }
std::uint64_t Writer::chunks() const { return state_->chunks(); }

}  // namespace shoal::mcap
