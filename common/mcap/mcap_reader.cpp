// SPDX-License-Identifier: Apache-2.0
#include "mcap/mcap_reader.hpp"

#include <fmt/format.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <utility>

#include "mcap/mcap_bytes.hpp"

namespace shoal::mcap {
namespace {

// A chunk may declare at most this many uncompressed bytes (shoal writes
// 1 MiB): a corrupt size must not make the reader allocate without bound.
constexpr std::uint64_t kMaxChunkBytes = 1ull << 30;
// Footer record and closing magic: what the last bytes of a whole file hold.
constexpr std::size_t kTailBytes = kRecordHeaderBytes + kFooterContentBytes + kMagic.size();
// The footer's bytes covered by the summary CRC: opcode, length,
// summary_start, summary_offset_start.
constexpr std::size_t kFooterCrcBytes = kRecordHeaderBytes + 8 + 8;
// The Chunk record's fields before its records.
struct ChunkHeader {
  std::uint64_t start_time = 0, end_time = 0, uncompressed_size = 0;
  std::uint32_t crc = 0;
  std::string compression;
  std::span<const std::byte> records;  // as far as they are there
};

/// Parses a Chunk record's content; false when its header is not all there.
/// The records field may be cut short (a truncated file): `records` is
/// what there is of it.
bool ParseChunkHeader(std::span<const std::byte> content, ChunkHeader& h, bool& cut) {
  ByteCursor c(content);
  h.start_time = c.U64();
  h.end_time = c.U64();
  h.uncompressed_size = c.U64();
  h.crc = c.U32();
  h.compression = c.String();
  const std::uint64_t length = c.U64();
  if (!c.ok()) return false;
  cut = length > c.remaining();
  h.records = c.Raw(std::min<std::uint64_t>(length, c.remaining()));
  return true;
}

}  // namespace

class Reader::State {
 public:
  explicit State(std::string path);
  ~State();
  State(const State&) = delete;
  State& operator=(const State&) = delete;
  bool Next(MessageView& out);

  std::map<std::uint16_t, SchemaRecord> schemas;
  std::map<std::uint16_t, ChannelRecord> channels;
  std::vector<AttachmentRecord> attachments;
  std::vector<MetadataRecord> metadata;
  std::string profile, library;
  bool complete = false;
  std::optional<Statistics> statistics;

 private:
  /// Where a record is: its offset in the file and, inside a chunk, its
  /// offset in the chunk's uncompressed records.
  struct Where {
    Where(std::uint64_t at) : offset(at) {}  // implicit: Fail(at, ...) for a whole record
    Where(std::uint64_t at, std::uint64_t in) : offset(at), in_chunk(in) {}
    std::uint64_t offset;
    std::optional<std::uint64_t> in_chunk;
  };
  [[noreturn]] void Fail(const Where& where, std::string_view what);
  void Truncated(std::uint64_t offset, std::string_view what);
  void ReadAt(std::uint64_t offset, std::span<std::byte> out);
  void ReadHeader();
  void ReadTail();
  void ReadSummary(std::uint64_t summary_start, std::uint64_t footer_at, std::uint32_t crc,
                   std::span<const std::byte> footer);
  void ParseStatistics(std::span<const std::byte> content, const Where& where);
  bool ReadRecord(MessageView& out);
  bool NextInChunk(MessageView& out);
  bool Dispatch(std::uint8_t opcode, std::span<const std::byte> content, const Where& where,
                MessageView& out);
  void OpenChunk(std::uint64_t at, bool cut);
  std::span<const std::byte> Decompress(const ChunkHeader& h, std::uint64_t at, bool cut);
  void ParseSchema(std::span<const std::byte> content, const Where& where);
  void ParseChannel(std::span<const std::byte> content, const Where& where);
  void ParseMessage(std::span<const std::byte> content, const Where& where, MessageView& out);
  void ParseAttachment(std::span<const std::byte> content, const Where& where);
  void ParseMetadata(std::span<const std::byte> content, const Where& where);
  void EndData(std::span<const std::byte> content, std::uint64_t at, std::uint32_t crc_before);

  std::string path_;
  std::FILE* file_ = nullptr;
  ZSTD_DCtx* zstd_ = nullptr;
  std::uint64_t size_ = 0;
  std::uint64_t file_pos_ = 0;  // where the FILE stands
  std::uint64_t offset_ = 0;    // the next record of the data section
  std::uint32_t data_crc_ = 0;  // CRC-32 of the bytes before offset_
  std::uint64_t summary_start_ = 0;
  bool done_ = false;
  std::optional<std::string> failure_;  // thrown by every Next() once set

  Bytes record_;  // the current record's content
  Bytes chunk_;   // the current chunk's records, decompressed
  std::span<const std::byte> chunk_records_;
  std::uint64_t chunk_at_ = 0;      // the next record in chunk_records_
  std::uint64_t chunk_offset_ = 0;  // the chunk's offset in the file
  bool chunk_cut_ = false;          // the chunk runs past the end of the file
};

Reader::State::State(std::string path) : path_(std::move(path)) {
  file_ = std::fopen(path_.c_str(), "rb");
  if (file_ == nullptr) {
    throw McapError(fmt::format("{}: cannot open: {}", path_, std::strerror(errno)));
  }
  zstd_ = ZSTD_createDCtx();
  if (zstd_ == nullptr || fseeko(file_, 0, SEEK_END) != 0) {
    std::fclose(file_);
    ZSTD_freeDCtx(zstd_);
    throw McapError(path_ + ": cannot set up reading");
  }
  size_ = static_cast<std::uint64_t>(ftello(file_));
  file_pos_ = size_;
  try {
    ReadHeader();
    ReadTail();
  } catch (...) {
    std::fclose(file_);
    ZSTD_freeDCtx(zstd_);
    throw;
  }
}

Reader::State::~State() {
  std::fclose(file_);
  ZSTD_freeDCtx(zstd_);
}

void Reader::State::Fail(const Where& where, std::string_view what) {
  std::string message = where.in_chunk
                            ? fmt::format("{}: offset {}: chunk record at +{}: {}", path_,
                                          where.offset, *where.in_chunk, what)
                            : fmt::format("{}: offset {}: {}", path_, where.offset, what);
  failure_ = message;
  throw McapError(message);
}

void Reader::State::Truncated(std::uint64_t offset, std::string_view what) {
  if (!failure_) failure_ = fmt::format("{}: offset {}: truncated: {}", path_, offset, what);
}

void Reader::State::ReadAt(std::uint64_t offset, std::span<std::byte> out) {
  if (offset != file_pos_ && fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0) {
    Fail(offset, fmt::format("cannot seek: {}", std::strerror(errno)));
  }
  file_pos_ = offset;
  if (std::fread(out.data(), 1, out.size(), file_) != out.size()) {
    Fail(offset, fmt::format("cannot read {} bytes: {}", out.size(),
                             std::ferror(file_) != 0 ? std::strerror(errno) : "end of file"));
  }
  file_pos_ += out.size();
}

void Reader::State::ReadHeader() {
  if (size_ < kMagic.size()) {
    Fail(0, fmt::format("truncated: the file has {} bytes, fewer than the magic's {}", size_,
                        kMagic.size()));
  }
  std::array<std::byte, kMagic.size() + kRecordHeaderBytes> head{};
  ReadAt(0, std::span(head).first(kMagic.size()));
  if (!std::equal(kMagic.begin(), kMagic.end(), head.begin())) {
    Fail(0, "not an MCAP file: the magic is wrong");
  }
  if (size_ < head.size()) Fail(kMagic.size(), "truncated: the file ends before its header");
  ReadAt(kMagic.size(), std::span(head).subspan(kMagic.size()));
  ByteCursor c{std::span(head).subspan(kMagic.size())};
  const std::uint8_t opcode = c.U8();
  const std::uint64_t length = c.U64();
  if (opcode != static_cast<std::uint8_t>(Opcode::kHeader)) {
    Fail(kMagic.size(),
         fmt::format("the first record has opcode 0x{:02x}, not a header's 0x01", opcode));
  }
  if (length > size_ - head.size()) {
    Fail(kMagic.size(), fmt::format("truncated: the header record of {} bytes runs past the "
                                    "end of the file at {}",
                                    length, size_));
  }
  record_.resize(length);
  ReadAt(head.size(), record_);
  ByteCursor h(record_);
  profile = h.String();
  library = h.String();
  if (!h.ok()) Fail(kMagic.size(), "header record malformed: its strings overrun it");
  data_crc_ = Crc32(record_, Crc32(head));
  offset_ = head.size() + length;
}

void Reader::State::ReadTail() {
  if (size_ < offset_ + kTailBytes) return;  // no room for a footer: truncated
  std::array<std::byte, kTailBytes> tail{};
  const std::uint64_t footer_at = size_ - kTailBytes;
  ReadAt(footer_at, tail);
  if (!std::equal(kMagic.begin(), kMagic.end(), tail.end() - kMagic.size())) return;
  ByteCursor c(tail);
  const std::uint8_t opcode = c.U8();
  const std::uint64_t length = c.U64();
  const std::uint64_t summary_start = c.U64();
  const std::uint64_t summary_offset_start = c.U64();
  const std::uint32_t crc = c.U32();
  if (opcode != static_cast<std::uint8_t>(Opcode::kFooter) || length != kFooterContentBytes) {
    Fail(footer_at, "the file ends with the magic but no footer record before it");
  }
  complete = true;
  summary_start_ = summary_start;
  if (summary_start == 0) return;  // no summary
  if (summary_start < offset_ || summary_start > footer_at) {
    Fail(footer_at, fmt::format("footer: summary_start {} is outside {}..{}", summary_start,
                                offset_, footer_at));
  }
  if (summary_offset_start != 0 &&
      (summary_offset_start < summary_start || summary_offset_start > footer_at)) {
    Fail(footer_at, fmt::format("footer: summary_offset_start {} is outside {}..{}",
                                summary_offset_start, summary_start, footer_at));
  }
  ReadSummary(summary_start, footer_at, crc, std::span(tail).first(kFooterCrcBytes));
}

void Reader::State::ReadSummary(std::uint64_t summary_start, std::uint64_t footer_at,
                                std::uint32_t crc, std::span<const std::byte> footer) {
  const std::size_t length = footer_at - summary_start;
  record_.resize(length);
  ReadAt(summary_start, record_);
  const std::uint32_t computed = Crc32(footer, Crc32(record_));
  if (crc != 0 && computed != crc) {
    Fail(summary_start, fmt::format("summary CRC mismatch: the footer says 0x{:08x}, the bytes "
                                    "give 0x{:08x}",
                                    crc, computed));
  }
  const std::span<const std::byte> summary = record_;
  for (std::size_t at = 0; at < length;) {
    ByteCursor c(summary.subspan(at));
    const std::uint8_t opcode = c.U8();
    const std::uint64_t content = c.U64();
    if (!c.ok() || content > c.remaining()) {
      Fail(summary_start + at, "summary record runs into the footer");
    }
    if (opcode == static_cast<std::uint8_t>(Opcode::kStatistics)) {
      ParseStatistics(c.Raw(content), summary_start + at);
    }
    at += kRecordHeaderBytes + content;
  }
}

void Reader::State::ParseStatistics(std::span<const std::byte> content, const Where& where) {
  ByteCursor c(content);
  Statistics s;
  s.message_count = c.U64();
  s.schema_count = c.U16();
  s.channel_count = c.U32();
  s.attachment_count = c.U32();
  s.metadata_count = c.U32();
  s.chunk_count = c.U32();
  s.message_start_time = c.U64();
  s.message_end_time = c.U64();
  ByteCursor counts(c.Raw(c.U32()));  // Map<uint16, uint64>
  while (counts.ok() && counts.remaining() > 0) {
    const std::uint16_t channel = counts.U16();
    s.channel_message_counts[channel] = counts.U64();
  }
  if (!c.ok() || !counts.ok()) Fail(where, "statistics record malformed: its fields overrun it");
  statistics = std::move(s);
}

bool Reader::State::Next(MessageView& out) {
  for (;;) {
    if (NextInChunk(out)) return true;
    if (failure_) throw McapError(*failure_);
    if (done_) return false;
    if (ReadRecord(out)) return true;
  }
}

bool Reader::State::ReadRecord(MessageView& out) {
  const std::uint64_t at = offset_;
  const std::uint64_t left = size_ - at;
  if (left == 0) {
    Truncated(at, "the file ends before the data end record");
    return false;
  }
  if (left < kRecordHeaderBytes) {
    Truncated(at, fmt::format("the file ends {} bytes into a record header", left));
    return false;
  }
  std::array<std::byte, kRecordHeaderBytes> head{};
  ReadAt(at, head);
  ByteCursor c(head);
  const std::uint8_t opcode = c.U8();
  const std::uint64_t length = c.U64();
  if (opcode == 0) Fail(at, "invalid opcode 0x00");
  if (length > left - kRecordHeaderBytes) {
    if (opcode == static_cast<std::uint8_t>(Opcode::kChunk)) {
      record_.resize(left - kRecordHeaderBytes);
      ReadAt(at + kRecordHeaderBytes, record_);
      OpenChunk(at, true);
    }
    Truncated(at, fmt::format("record (opcode 0x{:02x}) of {} bytes runs past the end of the file "
                              "at {}",
                              opcode, kRecordHeaderBytes + length, size_));
    return false;
  }
  record_.resize(length);
  ReadAt(at + kRecordHeaderBytes, record_);
  const std::uint32_t crc_before = data_crc_;
  data_crc_ = Crc32(record_, Crc32(head, data_crc_));
  offset_ = at + kRecordHeaderBytes + length;
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::kChunk:
      OpenChunk(at, false);
      return false;
    case Opcode::kAttachment:
      ParseAttachment(record_, at);
      return false;
    case Opcode::kMetadata:
      ParseMetadata(record_, at);
      return false;
    case Opcode::kDataEnd:
      EndData(record_, at, crc_before);
      return false;
    case Opcode::kFooter:  // a file without DataEnd: its data ends here all the same
      done_ = true;
      if (!complete) Truncated(size_, "the file ends after its footer, without the closing magic");
      return false;
    default:
      return Dispatch(opcode, record_, at, out);
  }
}

bool Reader::State::Dispatch(std::uint8_t opcode, std::span<const std::byte> content,
                             const Where& where, MessageView& out) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::kSchema:
      ParseSchema(content, where);
      return false;
    case Opcode::kChannel:
      ParseChannel(content, where);
      return false;
    case Opcode::kMessage:
      ParseMessage(content, where, out);
      return true;
    default:
      return false;  // unknown, private, or not for a linear read: skipped
  }
}

bool Reader::State::NextInChunk(MessageView& out) {
  while (chunk_at_ < chunk_records_.size()) {
    const Where where{chunk_offset_, chunk_at_};
    ByteCursor c(chunk_records_.subspan(chunk_at_));
    const std::uint8_t opcode = c.U8();
    const std::uint64_t length = c.U64();
    if (!c.ok() || length > c.remaining()) {
      chunk_at_ = chunk_records_.size();
      if (chunk_cut_) return false;  // the cut: the truncation error follows
      Fail(where, "record runs past the end of its chunk");
    }
    if (opcode == 0) Fail(where, "invalid opcode 0x00");
    chunk_at_ += kRecordHeaderBytes + length;
    if (Dispatch(opcode, c.Raw(length), where, out)) return true;
  }
  return false;
}

void Reader::State::OpenChunk(std::uint64_t at, bool cut) {
  ChunkHeader h;
  bool records_cut = false;
  if (!ParseChunkHeader(record_, h, records_cut)) {
    if (cut) return;  // cut inside the chunk's header: nothing of it to read
    Fail(at, "chunk record malformed: its fields overrun it");
  }
  if (!cut && records_cut) Fail(at, "chunk record malformed: its records overrun it");
  if (h.uncompressed_size > kMaxChunkBytes) {
    Fail(at, fmt::format("chunk of {} uncompressed bytes is over the reader's limit of {}",
                         h.uncompressed_size, kMaxChunkBytes));
  }
  const std::span<const std::byte> records = Decompress(h, at, cut);
  if (!cut && h.crc != 0) {
    const std::uint32_t computed = Crc32(records);
    if (computed != h.crc) {
      Fail(at, fmt::format("chunk CRC mismatch: the chunk says 0x{:08x}, its records give "
                           "0x{:08x}",
                           h.crc, computed));
    }
  }
  chunk_records_ = records;
  chunk_at_ = 0;
  chunk_offset_ = at;
  chunk_cut_ = cut;
}

std::span<const std::byte> Reader::State::Decompress(const ChunkHeader& h, std::uint64_t at,
                                                     bool cut) {
  if (h.compression == kCompressionNone) {
    if (!cut && h.records.size() != h.uncompressed_size) {
      Fail(at, fmt::format("stored chunk holds {} bytes of records, not the {} it declares",
                           h.records.size(), h.uncompressed_size));
    }
    return h.records;
  }
  if (h.compression != kCompressionZstd) {
    Fail(at, fmt::format("chunk compression '{}' is not supported (only zstd, or none)",
                         h.compression));
  }
  chunk_.resize(h.uncompressed_size);
  if (cut) {  // what zstd decodes of the bytes that are there
    ZSTD_DCtx_reset(zstd_, ZSTD_reset_session_only);
    ZSTD_inBuffer in{h.records.data(), h.records.size(), 0};
    ZSTD_outBuffer out{chunk_.data(), chunk_.size(), 0};
    while (in.pos < in.size && out.pos < out.size) {
      const std::size_t before = in.pos + out.pos;
      const std::size_t r = ZSTD_decompressStream(zstd_, &out, &in);
      if (ZSTD_isError(r) != 0 || r == 0 || in.pos + out.pos == before) break;
    }
    return std::span<const std::byte>(chunk_).first(out.pos);
  }
  const std::size_t n =
      ZSTD_decompressDCtx(zstd_, chunk_.data(), chunk_.size(), h.records.data(), h.records.size());
  if (ZSTD_isError(n) != 0) {
    Fail(at, fmt::format("chunk does not decompress: zstd: {}", ZSTD_getErrorName(n)));
  }
  if (n != h.uncompressed_size) {
    Fail(at, fmt::format("chunk decompresses to {} bytes, not the {} it declares", n,
                         h.uncompressed_size));
  }
  return chunk_;
}

void Reader::State::ParseSchema(std::span<const std::byte> content, const Where& where) {
  ByteCursor c(content);
  SchemaRecord s;
  s.id = c.U16();
  s.name = c.String();
  s.encoding = c.String();
  s.data = c.String();
  if (!c.ok()) Fail(where, "schema record malformed: its fields overrun it");
  if (s.id == 0) return;  // invalid, to be ignored (the specification)
  schemas.insert_or_assign(s.id, std::move(s));
}

void Reader::State::ParseChannel(std::span<const std::byte> content, const Where& where) {
  ByteCursor c(content);
  ChannelRecord ch;
  ch.id = c.U16();
  ch.schema_id = c.U16();
  ch.topic = c.String();
  ch.message_encoding = c.String();
  c.StringMap(ch.metadata);
  if (!c.ok()) Fail(where, "channel record malformed: its fields overrun it");
  if (ch.schema_id != 0 && !schemas.contains(ch.schema_id)) {
    Fail(where, fmt::format("channel {} ({}) has schema {}, which no schema record before it "
                            "defines",
                            ch.id, ch.topic, ch.schema_id));
  }
  channels.insert_or_assign(ch.id, std::move(ch));
}

void Reader::State::ParseMessage(std::span<const std::byte> content, const Where& where,
                                 MessageView& out) {
  if (content.size() < kMessagePrefixBytes) {
    Fail(where, fmt::format("message record of {} bytes is shorter than its {}-byte header",
                            content.size(), kMessagePrefixBytes));
  }
  ByteCursor c(content);
  out.channel_id = c.U16();
  out.sequence = c.U32();
  out.log_time = c.U64();
  out.publish_time = c.U64();
  out.data = content.subspan(kMessagePrefixBytes);
  if (!channels.contains(out.channel_id)) {
    Fail(where, fmt::format("message on channel {}, which no channel record before it defines",
                            out.channel_id));
  }
}

void Reader::State::ParseAttachment(std::span<const std::byte> content, const Where& where) {
  ByteCursor c(content);
  AttachmentRecord a;
  a.log_time = c.U64();
  a.create_time = c.U64();
  a.name = c.String();
  a.media_type = c.String();
  const auto data = c.Raw(c.U64());
  const std::size_t crc_covers = c.offset();
  const std::uint32_t crc = c.U32();
  if (!c.ok()) Fail(where, "attachment record malformed: its fields overrun it");
  const std::uint32_t computed = Crc32(content.first(crc_covers));
  if (crc != 0 && computed != crc) {
    Fail(where, fmt::format("attachment {}: CRC mismatch: the record says 0x{:08x}, its bytes "
                            "give 0x{:08x}",
                            a.name, crc, computed));
  }
  a.data.assign(reinterpret_cast<const char*>(data.data()), data.size());
  attachments.push_back(std::move(a));
}

void Reader::State::ParseMetadata(std::span<const std::byte> content, const Where& where) {
  ByteCursor c(content);
  MetadataRecord m;
  m.name = c.String();
  c.StringMap(m.values);
  if (!c.ok()) Fail(where, "metadata record malformed: its fields overrun it");
  metadata.push_back(std::move(m));
}

void Reader::State::EndData(std::span<const std::byte> content, std::uint64_t at,
                            std::uint32_t crc_before) {
  ByteCursor c(content);
  const std::uint32_t crc = c.U32();
  if (!c.ok()) Fail(at, "data end record malformed: shorter than its CRC");
  if (crc != 0 && crc != crc_before) {
    Fail(at, fmt::format("data section CRC mismatch: the data end says 0x{:08x}, the bytes "
                         "before it give 0x{:08x}",
                         crc, crc_before));
  }
  done_ = true;
  if (!complete) {
    Truncated(size_,
              "the file ends after the data end record, without its footer and closing "
              "magic");
  } else if (summary_start_ != 0 && summary_start_ != offset_) {
    Fail(at, fmt::format("the footer's summary starts at {}, not after the data end at {}",
                         summary_start_, offset_));
  }
}

Reader::Reader(const std::string& path) : state_(std::make_unique<State>(path)) {}
Reader::~Reader() = default;
bool Reader::Next(MessageView& out) { return state_->Next(out); }
const std::map<std::uint16_t, SchemaRecord>& Reader::schemas() const { return state_->schemas; }
const std::map<std::uint16_t, ChannelRecord>& Reader::channels() const { return state_->channels; }
const std::vector<AttachmentRecord>& Reader::attachments() const { return state_->attachments; }
const std::vector<MetadataRecord>& Reader::metadata() const { return state_->metadata; }
const std::string& Reader::profile() const { return state_->profile; }
const std::string& Reader::library() const { return state_->library; }
bool Reader::complete() const { return state_->complete; }
const std::optional<Statistics>& Reader::statistics() const { return state_->statistics; }

}  // namespace shoal::mcap
