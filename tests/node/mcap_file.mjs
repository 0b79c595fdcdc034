// SPDX-License-Identifier: Apache-2.0
// Opening a run.mcap with @mcap/core's indexed reader (which needs a right
// summary section and indexes), zstd chunks decompressed by
// @foxglove/wasm-zstd, and CDR payloads decoded by
// @foxglove/omgidl-serialization from the file's own omgidl schemas.
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import * as zstd from "@foxglove/wasm-zstd";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";
// CommonJS packages: their exports come through the default import.
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;


/** An IReadable over a file handle. */
async function fileReadable(path) {
  const fh = await open(path, "r");
  const { size } = await fh.stat();
  return {
    fh,
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buf = Buffer.alloc(Number(length));
      await fh.read(buf, 0, Number(length), Number(offset));
      return new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
    },
  };
}

export async function openMcap(path) {
  await zstd.isLoaded;
  const readable = await fileReadable(path);
  const reader = await McapIndexedReader.Initialize({
    readable,
    decompressHandlers: { zstd: (buf, size) => zstd.decompress(buf, Number(size)) },
  });
  return { reader, close: () => readable.fh.close() };
}

/** A decoder per channel: CDR through its omgidl schema, JSON through JSON.parse. */
export function decoders(reader) {
  const out = new Map();
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    if (ch.messageEncoding === "cdr") {
      if (!schema || schema.encoding !== "omgidl") throw new Error(`${ch.topic}: no omgidl schema`);
      const text = new TextDecoder().decode(schema.data);
      const r = new MessageReader(schema.name, parseIDL(text));
      out.set(id, (data) => r.readMessage(data));
    } else if (ch.messageEncoding === "json") {
      out.set(id, (data) => JSON.parse(new TextDecoder().decode(data)));
    } else {
      throw new Error(`${ch.topic}: unexpected message encoding ${ch.messageEncoding}`);
    }
  }
  return out;
}
