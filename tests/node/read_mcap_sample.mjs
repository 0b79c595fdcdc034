// SPDX-License-Identifier: Apache-2.0
// shoal's MCAP files through an implementation that is not shoal's: the
// files of tests/mcap/mcap_sample.cpp read with @mcap/core, indexed
// (footer, summary, chunk and message indexes: McapIndexedReader) and
// streamed (every record in file order: McapStreamReader). Checks the
// counts, the topics, every message's bytes, the attachment, the metadata
// and the statistics against the sample's own account (sample.json), and the
// summary offsets and data section CRC, which @mcap/core does not check.
//
//   SHOAL_MCAP_SAMPLE=<mcap_sample executable> node read_mcap_sample.mjs
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import zstd from "@foxglove/wasm-zstd";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const sample = process.env.SHOAL_MCAP_SAMPLE;
if (!sample) throw new Error("SHOAL_MCAP_SAMPLE (the mcap_sample executable) is not set");

const hex = (bytes) => Buffer.from(bytes.buffer, bytes.byteOffset, bytes.byteLength).toString("hex");
const decompressHandlers = { zstd: (buffer, size) => zstd.decompress(buffer, Number(size)) };

// CRC-32 (IEEE), as zlib computes it (node 18 has no zlib.crc32).
const crcTable = Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

function checkMessage(got, want, where) {
  assert.equal(got.channelId, want.channel, `${where}: channel`);
  assert.equal(got.sequence, want.sequence, `${where}: sequence`);
  assert.equal(got.logTime, BigInt(want.log_time), `${where}: log_time`);
  assert.equal(got.publishTime, BigInt(want.publish_time), `${where}: publish_time`);
  assert.equal(hex(got.data), want.data, `${where}: data`);
}

function checkSchemasAndChannels(schemasById, channelsById, expected, name) {
  assert.equal(schemasById.size, expected.schemas.length, `${name}: schemas`);
  for (const s of expected.schemas) {
    const got = schemasById.get(s.id);
    assert.ok(got, `${name}: schema ${s.id} missing`);
    assert.equal(got.name, s.name);
    assert.equal(got.encoding, s.encoding);
    assert.equal(Buffer.from(got.data).toString("utf8"), s.data);
  }
  assert.equal(channelsById.size, expected.channels.length, `${name}: channels`);
  for (const c of expected.channels) {
    const got = channelsById.get(c.id);
    assert.ok(got, `${name}: channel ${c.id} missing`);
    assert.equal(got.topic, c.topic);
    assert.equal(got.schemaId, c.schema_id);
    assert.equal(got.messageEncoding, c.message_encoding);
    assert.deepEqual(Object.fromEntries(got.metadata), c.metadata, `${name}: ${c.topic} metadata`);
  }
}

function checkStatistics(s, expected, file) {
  const e = expected.statistics;
  assert.ok(s, `${file.name}: no statistics`);
  assert.equal(s.messageCount, BigInt(e.message_count));
  assert.equal(s.schemaCount, e.schema_count);
  assert.equal(s.channelCount, e.channel_count);
  assert.equal(s.attachmentCount, e.attachment_count);
  assert.equal(s.metadataCount, e.metadata_count);
  assert.equal(s.chunkCount, file.chunk_count);
  assert.equal(s.messageStartTime, BigInt(e.message_start_time));
  assert.equal(s.messageEndTime, BigInt(e.message_end_time));
  const counts = Object.fromEntries([...s.channelMessageCounts].map(([k, v]) => [k, Number(v)]));
  assert.deepEqual(counts, e.channel_message_counts, `${file.name}: channel message counts`);
}

function checkAttachment(got, want, where) {
  assert.equal(got.name, want.name, where);
  assert.equal(got.mediaType, want.media_type, where);
  assert.equal(got.logTime, BigInt(want.log_time), where);
  assert.equal(got.createTime, BigInt(want.create_time), where);
  assert.equal(hex(got.data), want.data, where);
}

// Every summary offset covers a run of records of its opcode and nothing
// else; the groups together are the summary. Parsed here from the bytes.
function checkSummaryOffsets(bytes, reader, name) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let covered = 0n;
  for (const [opcode, g] of reader.summaryOffsetsByOpcode) {
    let at = g.groupStart;
    const end = g.groupStart + g.groupLength;
    while (at < end) {
      assert.equal(view.getUint8(Number(at)), opcode, `${name}: record at ${at} in group ${opcode}`);
      at += 9n + view.getBigUint64(Number(at) + 1, true);
    }
    assert.equal(at, end, `${name}: group ${opcode} ends inside a record`);
    covered += g.groupLength;
  }
  const summaryLength = reader.footer.summaryOffsetStart - reader.footer.summaryStart;
  assert.equal(covered, summaryLength, `${name}: the groups do not cover the summary`);
  assert.deepEqual([...reader.summaryOffsetsByOpcode.keys()].sort((a, b) => a - b),
                   [0x03, 0x04, 0x08, 0x0a, 0x0b, 0x0d], `${name}: summary groups`);
}

async function checkIndexed(bytes, expected, file) {
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const name = `${file.name} (indexed)`;
  assert.equal(reader.header.library, expected.library);
  assert.equal(reader.header.profile, "");
  checkSchemasAndChannels(reader.schemasById, reader.channelsById, expected, name);
  checkStatistics(reader.statistics, expected, file);
  assert.equal(reader.chunkIndexes.length, file.chunk_count);
  assert.ok(file.chunk_count > 2, `${name}: only ${file.chunk_count} chunks`);
  checkSummaryOffsets(bytes, reader, name);
  assert.ok(reader.dataSectionCrc, `${name}: no data section CRC`);
  assert.equal(crc32(bytes.subarray(0, Number(reader.dataEndOffset))), reader.dataSectionCrc,
               `${name}: data section CRC`);

  // Every message, through the chunk and message indexes (in log time order).
  const want = new Map(expected.messages.map((m) => [`${m.channel}:${m.sequence}`, m]));
  let n = 0;
  let last = 0n;
  for await (const m of reader.readMessages()) {
    const key = `${m.channelId}:${m.sequence}`;
    assert.ok(want.has(key), `${name}: unexpected message ${key}`);
    checkMessage(m, want.get(key), `${name}: message ${key}`);
    assert.ok(m.logTime >= last, `${name}: message ${key} out of log time order`);
    last = m.logTime;
    n++;
  }
  assert.equal(n, expected.messages.length, `${name}: messages`);
  // One topic: the per-channel message index offsets.
  const events = expected.channels.find((c) => c.topic === "/shoal/events");
  let e = 0;
  for await (const m of reader.readMessages({ topics: ["/shoal/events"] })) {
    assert.equal(m.channelId, events.id);
    e++;
  }
  assert.equal(e, expected.messages.filter((m) => m.channel === events.id).length, `${name}: events`);

  const attachments = [];
  for await (const a of reader.readAttachments()) attachments.push(a);
  assert.equal(attachments.length, expected.attachments.length, `${name}: attachments`);
  checkAttachment(attachments[0], expected.attachments[0], `${name}: attachment`);
  const metadata = [];
  for await (const m of reader.readMetadata()) metadata.push(m);
  assert.deepEqual(metadata.map((m) => ({ name: m.name, values: Object.fromEntries(m.metadata) })),
                   expected.metadata, `${name}: metadata`);
}

function checkStream(bytes, expected, file) {
  const reader = new McapStreamReader({ decompressHandlers });
  reader.append(bytes);
  const name = `${file.name} (stream)`;
  const schemas = new Map();
  const channels = new Map();
  const messages = [];
  const attachments = [];
  const metadata = [];
  const seen = {};
  let dataEnded = false;
  let statistics;
  for (let r; (r = reader.nextRecord());) {
    seen[r.type] = (seen[r.type] ?? 0) + 1;
    if (dataEnded) {
      if (r.type === "Statistics") statistics = r;
      continue;  // the summary repeats schemas and channels
    }
    if (r.type === "Schema") schemas.set(r.id, r);
    if (r.type === "Channel") {
      assert.ok(r.schemaId === 0 || schemas.has(r.schemaId), `${name}: channel before its schema`);
      channels.set(r.id, r);
    }
    if (r.type === "Message") {
      assert.ok(channels.has(r.channelId), `${name}: message before its channel`);
      messages.push(r);
    }
    if (r.type === "Attachment") attachments.push(r);
    if (r.type === "Metadata") metadata.push(r);
    if (r.type === "DataEnd") dataEnded = true;
  }
  assert.ok(reader.done(), `${name}: not read to the closing magic`);
  checkSchemasAndChannels(schemas, channels, expected, name);
  assert.equal(messages.length, expected.messages.length, `${name}: messages`);
  messages.forEach((m, i) => checkMessage(m, expected.messages[i], `${name}: message ${i}`));
  assert.equal(attachments.length, 1, `${name}: attachments`);
  checkAttachment(attachments[0], expected.attachments[0], `${name}: attachment`);
  assert.deepEqual(metadata.map((m) => m.name), expected.metadata.map((m) => m.name));
  checkStatistics(statistics, expected, file);
  assert.equal(seen.MessageIndex > 0, true, `${name}: no message index`);
  assert.equal(seen.ChunkIndex, file.chunk_count, `${name}: chunk indexes`);
  assert.equal(seen.AttachmentIndex, 1, `${name}: attachment indexes`);
  assert.equal(seen.MetadataIndex, 2, `${name}: metadata indexes`);
  assert.equal(seen.Footer, 1);
}

const dir = mkdtempSync(join(tmpdir(), "shoal-mcap-sample-"));
try {
  execFileSync(sample, [dir], { stdio: "inherit" });
  const expected = JSON.parse(readFileSync(join(dir, "sample.json"), "utf8"));
  await zstd.isLoaded;
  for (const file of expected.files) {
    const bytes = new Uint8Array(readFileSync(join(dir, file.name)));
    await checkIndexed(bytes, expected, file);
    checkStream(bytes, expected, file);
    console.log(`${file.name}: ${expected.messages.length} messages in ${file.chunk_count} chunks, ` +
                `${bytes.byteLength} bytes: read alike by McapIndexedReader and McapStreamReader`);
  }
} finally {
  rmSync(dir, { recursive: true, force: true });
}
