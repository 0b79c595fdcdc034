// node ws_live.mjs URL [--count N] [--timeout-s S]
// A Foxglove WebSocket client (@foxglove/ws-protocol, not shoal's) during a
// live run: subscribes to /shoal/GroundTruth, decodes N messages with
// @foxglove/omgidl-serialization from the advertised omgidl schema and
// checks their steps and stamps increase. Beside it, a second client
// subscribes to every channel and never reads a byte (its socket paused):
// the server must drop its frames, not slow anyone. Prints a JSON line;
// exits 1 naming what failed.
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";
// CommonJS packages: their exports come through the default import.
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;
const { FoxgloveClient } = wsProtocol;


const args = process.argv.slice(2);
const url = args[0];
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? Number(args[i + 1]) : dflt;
};
const want = opt("--count", 100);
const timeoutS = opt("--timeout-s", 60);
if (!url) {
  console.error("usage: node ws_live.mjs ws://HOST:PORT [--count N] [--timeout-s S]");
  process.exit(2);
}
const fail = (msg) => {
  console.error(`ws_live: ${msg}`);
  process.exit(1);
};
setTimeout(() => fail(`fewer than ${want} GroundTruth messages within ${timeoutS} s (got ${got.length})`),
           timeoutS * 1000).unref();

// The client that never reads: subscribes to everything, then pauses.
const stuck = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
stuck.on("message", (data, isBinary) => {
  if (isBinary) return;
  const msg = JSON.parse(data.toString());
  if (msg.op !== "advertise") return;
  const subs = msg.channels.map((c, i) => ({ id: 1000 + i + (stuck.nextId ?? 0), channelId: c.id }));
  stuck.nextId = (stuck.nextId ?? 0) + msg.channels.length;
  stuck.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
  stuck._socket.pause();  // from now on it reads nothing
});
stuck.on("error", () => {});

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
let serverInfo = null, reader = null, subscription = null;
const got = [];
client.on("serverInfo", (info) => { serverInfo = info; });
client.on("advertise", (channels) => {
  if (subscription !== null) return;
  const ch = channels.find((c) => c.topic === "/shoal/GroundTruth");
  if (!ch) return;  // advertised when the first sample arrives
  if (ch.encoding !== "cdr" || ch.schemaEncoding !== "omgidl") fail(`GroundTruth advertised as ${ch.encoding}/${ch.schemaEncoding}`);
  reader = new MessageReader(ch.schemaName, parseIDL(ch.schema));
  subscription = client.subscribe(ch.id);
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  if (subscriptionId !== subscription) return;
  const g = reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  got.push({ step: BigInt(g.step), stamp: BigInt(g.stamp_ns), timestamp: BigInt(timestamp),
             vehicles: g.vehicles.length });
  if (got.length < want) return;
  client.close();
  stuck.terminate();
  if (!serverInfo) fail("no serverInfo before the messages");
  for (let i = 1; i < got.length; ++i) {
    if (!(got[i].step > got[i - 1].step)) fail(`step ${got[i].step} after ${got[i - 1].step}`);
    if (!(got[i].stamp > got[i - 1].stamp)) fail(`stamp ${got[i].stamp} after ${got[i - 1].stamp}`);
  }
  for (const m of got) if (m.timestamp !== m.stamp) fail(`message timestamp ${m.timestamp} is not its stamp ${m.stamp}`);
  console.log(JSON.stringify({ server: serverInfo.name, messages: got.length,
                               first_step: Number(got[0].step), last_step: Number(got.at(-1).step),
                               vehicles: got[0].vehicles }));
  process.exit(0);
});
client.on("error", (e) => fail(`client error: ${e?.message ?? e}`));
