// SPDX-License-Identifier: Apache-2.0
// What the MCAP reader (mcap/mcap_reader.hpp) makes of damaged files: cut
// short anywhere, a byte flipped in a chunk, an index, an attachment or the
// summary, a wrong magic; and of hand-made files with records it does not
// know or fields that lie.
#include <fmt/format.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "mcap/mcap_bytes.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_writer.hpp"
#include "mcap_test_util.hpp"

using namespace shoal::mcap;
using namespace shoal::mcap::test;

namespace {

/// 200 messages on 3 channels in chunks of about 512 bytes, an attachment
/// and a metadata record half way. Returns the payloads, each unique and
/// none inside another.
std::vector<std::string> WriteRun(const std::string& path, Compression compression) {
  WriterOptions options;
  options.compression = compression;
  options.chunk_size = 512;
  Writer w(path, options);
  const std::uint16_t schema = w.AddSchema("s", "jsonschema", "{}");
  for (int c = 0; c < 3; ++c) w.AddChannel(schema, fmt::format("/c{}", c), "json");
  std::vector<std::string> payloads;
  for (int i = 0; i < 200; ++i) {
    payloads.push_back(
        fmt::format("<m{:04}>", i) +
        std::string(static_cast<std::size_t>(i * 13 % 60), static_cast<char>('a' + i % 26)));
    const auto t = static_cast<std::uint64_t>(i) * 1000;
    w.Write(static_cast<std::uint16_t>(i % 3), static_cast<std::uint32_t>(i), t, t,
            AsBytes(payloads.back()));
    if (i == 100) {
      w.Attach("scene.json", "application/json", AsBytes("{\"scene\": 1}"), t, 0);
      w.AddMetadata("run", {{"seed", "7"}});
    }
  }
  return payloads;
}

/// What a reader gets from a file: the payloads up to its error, the error.
struct Outcome {
  std::vector<std::string> payloads;
  std::string error;
};

Outcome ReadUntilError(const std::string& path) {
  Outcome o;
  try {
    Reader r(path);
    MessageView m;
    while (r.Next(m)) o.payloads.push_back(AsString(m.data));
  } catch (const McapError& e) {
    o.error = e.what();
  }
  return o;
}

/// The N of the first "offset N" in an error; -1 when it names none.
long long OffsetIn(const std::string& error) {
  const std::size_t at = error.find("offset ");
  return at == std::string::npos ? -1 : std::stoll(error.substr(at + 7));
}

bool IsPrefix(const std::vector<std::string>& part, const std::vector<std::string>& whole) {
  return part.size() <= whole.size() && std::equal(part.begin(), part.end(), whole.begin());
}

/// The first record of `opcode` at or after record `from`.
std::size_t FindRecord(const std::vector<TopRecord>& records, std::uint8_t opcode,
                       std::size_t from = 0) {
  for (std::size_t i = from; i < records.size(); ++i) {
    if (records[i].opcode == opcode) return i;
  }
  FAIL("no record of opcode " << int{opcode});
  return 0;
}

// The Chunk record's fields before its records field, without compression
// name: start, end, uncompressed_size, crc, the name's length, records' length.
constexpr std::size_t kChunkFields = 8 + 8 + 8 + 4 + 4 + 8;

}  // namespace

TEST_CASE(
    "mcap: a stored file cut anywhere yields every whole message before the cut, then the "
    "offset it stops at",
    "[mcap]") {
  TempFile src("cut-none"), part("cut-none-part");
  const std::vector<std::string> payloads = WriteRun(src.str(), Compression::kNone);
  const Bytes file = ReadFile(src.str());
  std::vector<std::size_t> ends;  // where each message record ends in the file
  std::vector<std::size_t> cuts = {file.size() - 1};
  for (const std::string& p : payloads) {
    const std::size_t at = Find(file, p);
    REQUIRE(at != std::string::npos);
    ends.push_back(at + p.size());
    cuts.push_back(ends.back());
    cuts.push_back(ends.back() - 1);
  }
  for (std::size_t cut = 0; cut < file.size(); cut += 11) cuts.push_back(cut);
  for (const std::size_t cut : cuts) {
    CAPTURE(cut);
    WriteFile(part.str(), std::span(file).first(cut));
    const Outcome o = ReadUntilError(part.str());
    const auto whole = std::count_if(ends.begin(), ends.end(), [&](auto e) { return e <= cut; });
    REQUIRE(o.payloads.size() == static_cast<std::size_t>(whole));
    REQUIRE(IsPrefix(o.payloads, payloads));
    REQUIRE_THAT(o.error,
                 Catch::Contains(part.str() + ": offset ") && Catch::Contains(": truncated: "));
    REQUIRE(OffsetIn(o.error) >= 0);
    REQUIRE(OffsetIn(o.error) <= static_cast<long long>(cut));
  }
}

TEST_CASE(
    "mcap: a compressed file cut anywhere yields the messages of every whole chunk before "
    "the cut, then the offset",
    "[mcap]") {
  TempFile src("cut-zstd"), part("cut-zstd-part");
  const std::vector<std::string> payloads = WriteRun(src.str(), Compression::kZstd);
  const Bytes file = ReadFile(src.str());
  const std::vector<TopRecord> records = Records(file);
  const std::size_t data_end = records[FindRecord(records, 0x0F)].offset;
  std::vector<std::size_t> cuts = {data_end, file.size() - 1};
  for (std::size_t cut = 0; cut < file.size(); cut += 7) cuts.push_back(cut);
  for (const std::size_t cut : cuts) {
    CAPTURE(cut);
    WriteFile(part.str(), std::span(file).first(cut));
    const Outcome o = ReadUntilError(part.str());
    std::uint64_t lower = 0, upper = 0;  // whole chunks before the cut; chunks begun
    for (std::size_t i = 0; i < records.size(); ++i) {
      if (records[i].opcode != 0x06) continue;
      if (records[i].end() <= cut) lower += IndexedMessages(file, records, i);
      if (records[i].offset < cut) upper += IndexedMessages(file, records, i);
    }
    REQUIRE(o.payloads.size() >= lower);
    REQUIRE(o.payloads.size() <= upper);
    REQUIRE(IsPrefix(o.payloads, payloads));
    REQUIRE_THAT(o.error, Catch::Contains(": truncated: "));
    REQUIRE(OffsetIn(o.error) >= 0);
    REQUIRE(OffsetIn(o.error) <= static_cast<long long>(cut));
    if (cut >= data_end) REQUIRE(o.payloads.size() == payloads.size());
  }
}

TEST_CASE("mcap: a compressed chunk cut in its middle still gives what zstd decodes of it",
          "[mcap]") {
  TempFile src("cut-big"), part("cut-big-part");
  std::vector<std::string> payloads;
  {
    Writer w(src.str());  // one chunk of about 200 KB: two zstd blocks at least
    const std::uint16_t channel = w.AddChannel(0, "/noise", "");
    std::uint32_t x = 12345;  // a linear congruential generator: data zstd cannot shrink much
    for (int i = 0; i < 2000; ++i) {
      std::string p = fmt::format("<m{:04}>", i);
      while (p.size() < 100) {
        x = x * 1103515245u + 12345u;
        p.push_back(static_cast<char>(x >> 24));
      }
      w.Write(channel, static_cast<std::uint32_t>(i), static_cast<std::uint64_t>(i),
              static_cast<std::uint64_t>(i), AsBytes(p));
      payloads.push_back(std::move(p));
    }
  }
  const Bytes file = ReadFile(src.str());
  const std::vector<TopRecord> records = Records(file);
  const TopRecord& chunk = records[FindRecord(records, 0x06)];
  const std::size_t cut = chunk.offset + chunk.length * 3 / 4;
  WriteFile(part.str(), std::span(file).first(cut));
  const Outcome o = ReadUntilError(part.str());
  CHECK(o.payloads.size() > 500);
  CHECK(o.payloads.size() < payloads.size());
  CHECK(IsPrefix(o.payloads, payloads));
  CHECK_THAT(o.error, Catch::Contains(
                          fmt::format("offset {}: truncated: record (opcode 0x06)", chunk.offset)));
}

TEST_CASE("mcap: a flipped byte inside a chunk is an error naming the chunk's offset", "[mcap]") {
  const Compression compression = GENERATE(Compression::kNone, Compression::kZstd);
  const bool zstd = compression == Compression::kZstd;
  TempFile src(zstd ? "flip-zstd" : "flip-none"), bad(zstd ? "flip-zstd-bad" : "flip-none-bad");
  const std::vector<std::string> payloads = WriteRun(src.str(), compression);
  Bytes file = ReadFile(src.str());
  const std::vector<TopRecord> records = Records(file);
  const std::size_t first = FindRecord(records, 0x06);
  const TopRecord& second = records[FindRecord(records, 0x06, first + 1)];
  const std::size_t names = zstd ? 4 : 0;  // the compression name
  const std::size_t records_start = second.offset + 9 + kChunkFields + names;
  file[records_start + (second.end() - records_start) / 2] ^= std::byte{0x10};
  WriteFile(bad.str(), file);
  const Outcome o = ReadUntilError(bad.str());
  CHECK(o.payloads.size() == IndexedMessages(file, records, first));  // the first chunk's
  const std::string where = fmt::format("{}: offset {}: chunk ", bad.str(), second.offset);
  if (zstd) {
    CHECK_THAT(o.error, Catch::Contains(where) &&
                            (Catch::Contains("CRC mismatch") || Catch::Contains("decompress")));
  } else {
    CHECK_THAT(o.error, Catch::Contains(where + "CRC mismatch"));
  }
}

TEST_CASE("mcap: a flipped byte outside the chunks fails the data, attachment or summary CRC",
          "[mcap]") {
  TempFile src("crc"), bad("crc-bad");
  const std::vector<std::string> payloads = WriteRun(src.str(), Compression::kZstd);
  const Bytes file = ReadFile(src.str());
  const std::vector<TopRecord> records = Records(file);
  const auto flipped = [&](std::size_t at) {
    Bytes copy = file;
    copy[at] ^= std::byte{0x01};
    WriteFile(bad.str(), copy);
    return ReadUntilError(bad.str());
  };

  SECTION("a message index: the data section CRC at the data end") {
    const TopRecord& index = records[FindRecord(records, 0x07)];
    const Outcome o = flipped(index.offset + 9 + 2 + 4);  // its first log_time
    CHECK(o.payloads == payloads);
    CHECK_THAT(o.error, Catch::Contains(fmt::format("offset {}: data section CRC mismatch",
                                                    records[FindRecord(records, 0x0F)].offset)));
  }
  SECTION("an attachment: its CRC, before the messages after it") {
    const TopRecord& attachment = records[FindRecord(records, 0x09)];
    const Outcome o = flipped(attachment.end() - 4 - 2);  // in its data
    CHECK(o.payloads.size() < payloads.size());
    CHECK_THAT(o.error, Catch::Contains(fmt::format("offset {}: attachment scene.json: CRC "
                                                    "mismatch",
                                                    attachment.offset)));
  }
  SECTION("the summary: its CRC, when the file is opened") {
    const TopRecord& statistics = records[FindRecord(records, 0x0B)];
    const Outcome o = flipped(statistics.offset + 9);
    CHECK(o.payloads.empty());
    CHECK_THAT(o.error, Catch::Contains(fmt::format(
                            "offset {}: summary CRC mismatch",
                            records[FindRecord(records, 0x03, FindRecord(records, 0x0F))].offset)));
  }
  SECTION("the closing magic: truncated, after every message") {
    const Outcome o = flipped(file.size() - 1);
    CHECK(o.payloads == payloads);
    CHECK_THAT(o.error, Catch::Contains(fmt::format("offset {}: truncated", file.size())));
  }
}

TEST_CASE("mcap: a file that is not MCAP is refused at offset 0", "[mcap]") {
  TempFile f("not-mcap");
  const std::string text = "shoal telemetry,step,t\n1,2,3\n";
  WriteFile(f.str(), AsBytes(text));
  CHECK_THROWS_WITH(Reader(f.str()),
                    Catch::Contains(f.str() + ": offset 0: not an MCAP file: the magic is wrong"));
  WriteFile(f.str(), {});
  CHECK_THROWS_WITH(Reader(f.str()), Catch::Contains("offset 0: truncated: the file has 0 bytes"));

  TempFile good("magic");
  { Writer(good.str()).Close(); }
  Bytes file = ReadFile(good.str());
  file[1] = std::byte{'X'};  // "MCAP" -> "XCAP"
  WriteFile(f.str(), file);
  CHECK_THROWS_WITH(Reader(f.str()), Catch::Contains("offset 0: not an MCAP file"));
}

namespace {

/// A hand-made file: magic and header, then the records a test writes.
class Craft {
 public:
  Craft() : w(bytes) {
    w.Raw(kMagic);
    const std::size_t at = w.BeginRecord(Opcode::kHeader);
    w.String("");
    w.String("craft");
    w.EndRecord(at);
  }
  /// Ends the data section (no CRC), a footer without summary, the magic.
  Bytes Finish() {
    w.U8(static_cast<std::uint8_t>(Opcode::kDataEnd));
    w.U64(4);
    w.U32(0);
    w.U8(static_cast<std::uint8_t>(Opcode::kFooter));
    w.U64(kFooterContentBytes);
    w.U64(0);
    w.U64(0);
    w.U32(0);
    w.Raw(kMagic);
    return bytes;
  }
  void Schema(std::uint16_t id) { Schema(w, id); }
  static void Schema(ByteWriter& to, std::uint16_t id) {
    const std::size_t at = to.BeginRecord(Opcode::kSchema);
    to.U16(id);
    to.String("s");
    to.String("jsonschema");
    to.String("{}");
    to.EndRecord(at);
  }
  void Channel(std::uint16_t id, std::uint16_t schema) { Channel(w, id, schema); }
  static void Channel(ByteWriter& to, std::uint16_t id, std::uint16_t schema) {
    const std::size_t at = to.BeginRecord(Opcode::kChannel);
    to.U16(id);
    to.U16(schema);
    to.String(fmt::format("/c{}", id));
    to.String("json");
    to.StringMap({});
    to.EndRecord(at);
  }
  static void Message(ByteWriter& to, std::uint16_t channel, std::string_view payload) {
    const std::size_t at = to.BeginRecord(Opcode::kMessage);
    to.U16(channel);
    to.U32(0);
    to.U64(5);
    to.U64(5);
    to.Raw(AsBytes(payload));
    to.EndRecord(at);
  }
  static void Unknown(ByteWriter& to, std::uint8_t opcode) {
    to.U8(opcode);
    to.U64(3);
    to.Raw(AsBytes("xyz"));
  }
  /// A Chunk record around `records`, stored as `compression` says.
  void Chunk(const Bytes& records, std::string_view compression, std::uint64_t uncompressed_size) {
    const std::size_t at = w.BeginRecord(Opcode::kChunk);
    w.U64(5);
    w.U64(5);
    w.U64(uncompressed_size);
    w.U32(0);  // no CRC
    w.String(compression);
    w.U64(records.size());
    w.Raw(records);
    w.EndRecord(at);
  }

  Bytes bytes;
  ByteWriter w;
};

Outcome ReadCrafted(const Bytes& file) {
  TempFile f("crafted");
  WriteFile(f.str(), file);
  return ReadUntilError(f.str());
}

}  // namespace

TEST_CASE("mcap: records of unknown opcode are skipped, in and outside chunks", "[mcap]") {
  Craft c;
  Craft::Unknown(c.w, 0x80);  // private
  c.Schema(1);
  Craft::Unknown(c.w, 0x42);  // reserved, not yet defined
  c.Channel(0, 1);
  Craft::Message(c.w, 0, "outside a chunk");  // allowed in the data section
  Bytes inner;
  ByteWriter in(inner);
  Craft::Unknown(in, 0x99);
  Craft::Channel(in, 1, 0);
  Craft::Message(in, 1, "inside a chunk");
  c.Chunk(inner, "", inner.size());
  Craft::Schema(c.w, 0);  // id 0: invalid, ignored
  const Outcome o = ReadCrafted(c.Finish());
  CHECK(o.error.empty());
  CHECK(o.payloads == std::vector<std::string>{"outside a chunk", "inside a chunk"});
}

TEST_CASE("mcap: fields that lie are errors naming the record's offset", "[mcap]") {
  Craft c;
  c.Schema(1);
  c.Channel(0, 1);
  const std::size_t at = c.bytes.size();
  Bytes inner;
  ByteWriter in(inner);
  Craft::Message(in, 0, "fine");

  SECTION("opcode 0") {
    c.w.U8(0);
    c.w.U64(0);
    CHECK_THAT(ReadCrafted(c.Finish()).error,
               Catch::Contains(fmt::format("offset {}: invalid opcode 0x00", at)));
  }
  SECTION("an unsupported compression, named") {
    c.Chunk(inner, "lz4", inner.size());
    CHECK_THAT(
        ReadCrafted(c.Finish()).error,
        Catch::Contains(fmt::format("offset {}: chunk compression 'lz4' is not supported", at)));
  }
  SECTION("zstd records that are not zstd") {
    c.Chunk(inner, "zstd", inner.size());
    CHECK_THAT(ReadCrafted(c.Finish()).error,
               Catch::Contains(fmt::format("offset {}: chunk does not decompress: zstd", at)));
  }
  SECTION("a chunk claiming more than the reader allocates") {
    c.Chunk(inner, "zstd", 1ull << 40);
    CHECK_THAT(ReadCrafted(c.Finish()).error,
               Catch::Contains(fmt::format("offset {}: chunk of 1099511627776 uncompressed bytes "
                                           "is over the reader's limit",
                                           at)));
  }
  SECTION("a record longer than the rest of the file") {
    c.w.U8(static_cast<std::uint8_t>(Opcode::kMetadata));
    c.w.U64(1'000'000);
    CHECK_THAT(ReadCrafted(c.Finish()).error,
               Catch::Contains(fmt::format("offset {}: truncated: record (opcode 0x0c) of "
                                           "1000009 bytes runs past the end of the file",
                                           at)));
  }
  SECTION("a record longer than its chunk") {
    Craft::Unknown(in, 0x80);
    inner[inner.size() - 3 - 8] = std::byte{200};  // its length: 200, not 3
    c.Chunk(inner, "", inner.size());
    CHECK_THAT(ReadCrafted(c.Finish()).error,
               Catch::Contains(fmt::format("offset {}: chunk record at +{}: record runs past the "
                                           "end of its chunk",
                                           at, inner.size() - 12)));
  }
  SECTION("a message before its channel") {
    Craft::Message(c.w, 4, "early");
    CHECK_THAT(ReadCrafted(c.Finish()).error,
               Catch::Contains(fmt::format("offset {}: message on channel 4, which no channel "
                                           "record before it defines",
                                           at)));
  }
  SECTION("a channel before its schema") {
    c.Channel(1, 9);
    CHECK_THAT(ReadCrafted(c.Finish()).error,
               Catch::Contains(fmt::format("offset {}: channel 1 (/c1) has schema 9", at)));
  }
}
