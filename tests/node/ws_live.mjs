// SPDX-License-Identifier: Apache-2.0
// node ws_live.mjs URL [--count N] [--timeout-s S] [--stuck-s S]
// A Foxglove WebSocket client (@foxglove/ws-protocol, not shoal's) during a
// live run: subscribes to /shoal/GroundTruth, decodes N messages with
// @foxglove/omgidl-serialization from the advertised omgidl schema and
// checks their steps and stamps increase. Beside it, a second client
// subscribes to every channel and never reads a byte (its socket paused):
// the server must drop its frames, not slow anyone. After the N messages
// the stuck client stays until the server's /api/clients says it lost
// frames (or --stuck-s passed), and what the server did for it is printed
// too. Prints a JSON line; exits 1 naming what failed.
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
const stuckS = opt("--stuck-s", 60);
if (!url) {
  console.error("usage: node ws_live.mjs ws://HOST:PORT [--count N] [--timeout-s S] [--stuck-s S]");
  process.exit(2);
}
const fail = (msg) => {
  console.error(`ws_live: ${msg}`);
  process.exit(1);
};
const gotAll = setTimeout(
  () => fail(`fewer than ${want} GroundTruth messages within ${timeoutS} s (got ${got.length})`),
  timeoutS * 1000);
gotAll.unref();

// The client that never reads: connects once the run's samples flow (so
// that its first advertise holds every channel), subscribes to all of
// them, then pauses its socket.
let stuck = null;
function connectStuck() {
  stuck = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  stuck.on("message", (data, isBinary) => {
    if (isBinary || stuck.subscribed) return;
    const msg = JSON.parse(data.toString());
    if (msg.op !== "advertise") return;
    stuck.subscribed = msg.channels.length;
    const subs = msg.channels.map((c, i) => ({ id: 1000 + i, channelId: c.id }));
    stuck.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
    stuck._socket.pause();  // from now on it reads nothing
  });
  stuck.on("error", () => {});
}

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
// The server's own account of the stuck client (GET /api/clients), polled
// until it dropped frames or --stuck-s passed: the last one seen.
async function stuckUntilDropped() {
  const api = url.replace(/^ws/, "http").replace(/\/$/, "") + "/api/clients";
  for (let i = 0; !stuck.subscribed; ++i) {
    if (i > 200) fail("the stuck client was never sent an advertise");
    await new Promise((done) => setTimeout(done, 50));
  }
  const port = `:${stuck._socket.localPort}`;
  const deadline = Date.now() + stuckS * 1000;
  let last = null;
  for (;;) {
    const r = await fetch(api);
    if (!r.ok) fail(`GET ${api}: ${r.status}`);
    const clients = await r.json();
    last = clients.find((c) => c.remote.endsWith(port)) ?? null;
    if (!last) fail(`/api/clients does not list the stuck client (${port}): ${JSON.stringify(clients)}`);
    if (last.dropped > 0 || Date.now() > deadline) return last;
    await new Promise((done) => setTimeout(done, 250));
  }
}

client.on("message", async ({ subscriptionId, timestamp, data }) => {
  if (subscriptionId !== subscription || got.length >= want) return;
  const g = reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  got.push({ step: BigInt(g.step), stamp: BigInt(g.stamp_ns), timestamp: BigInt(timestamp),
             vehicles: g.vehicles.length });
  if (got.length === Math.min(10, want)) connectStuck();
  if (got.length !== want) return;
  client.close();
  clearTimeout(gotAll);
  if (!serverInfo) fail("no serverInfo before the messages");
  for (let i = 1; i < got.length; ++i) {
    if (!(got[i].step > got[i - 1].step)) fail(`step ${got[i].step} after ${got[i - 1].step}`);
    if (!(got[i].stamp > got[i - 1].stamp)) fail(`stamp ${got[i].stamp} after ${got[i - 1].stamp}`);
  }
  for (const m of got) if (m.timestamp !== m.stamp) fail(`message timestamp ${m.timestamp} is not its stamp ${m.stamp}`);
  const stuckStats = await stuckUntilDropped();
  stuck.terminate();
  console.log(JSON.stringify({ server: serverInfo.name, messages: got.length,
                               first_step: Number(got[0].step), last_step: Number(got.at(-1).step),
                               vehicles: got[0].vehicles, stuck: stuckStats }));
  process.exit(0);
});
client.on("error", (e) => fail(`client error: ${e?.message ?? e}`));
