// SPDX-License-Identifier: Apache-2.0
// Malformed input closes that client only (agents/view/foxglove_server):
// raw ws clients send garbage text, JSON without an op, fields of the wrong
// type, an unknown op, an op that needs a capability and a binary frame;
// each is closed with 1002 (protocol error) or 1003 (unsupported data) and a
// reason, while a FoxgloveClient on the same server goes on receiving every
// message the probe publishes. A subscribe to an unknown channel and a
// reused subscription id get an error status and the client is kept.
import assert from "node:assert/strict";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

import { closed, connect, run, startProbe, statsOf, withTimeout } from "./probe.mjs";

const { FoxgloveClient } = wsProtocol;
const COUNT = 300;
const RATE = 50;  // 6 s of publishing: the bad clients come and go meanwhile

const CASES = [
  { name: "garbage text", frame: "this is not json {", code: 1002, reason: /not JSON/ },
  { name: "JSON without op", frame: '{"subscriptions":[]}', code: 1002,
    reason: /no string field "op"/ },
  { name: "JSON that is not an object", frame: "[1,2,3]", code: 1002, reason: /not a JSON object/ },
  { name: "a field of the wrong type",
    frame: '{"op":"subscribe","subscriptions":[{"id":"a","channelId":1}]}', code: 1002,
    reason: /subscriptions\[0\]\.id is not a uint32/ },
  { name: "an unknown op", frame: '{"op":"launch"}', code: 1002, reason: /unknown op "launch"/ },
  { name: "an op that needs a capability", frame: '{"op":"advertise","channels":[]}',
    code: 1003, reason: /not supported/ },
  { name: "a binary frame", frame: Buffer.from([1, 1, 0, 0, 0, 9, 9]), code: 1003,
    reason: /binary messages are not supported/ },
];

async function main() {
  const probe = startProbe(["--port", "0", "--count", String(COUNT), "--rate", String(RATE),
                            "--size", "64", "--time-limit", "120"]);
  const port = await probe.port();

  // The good client: subscribes to /probe/json and counts what arrives.
  const ws = new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const good = new FoxgloveClient({ ws });
  const channels = await withTimeout(new Promise((resolve) => good.on("advertise", resolve)),
                                     10000, "advertise");
  const json = channels.find((c) => c.topic === "/probe/json");
  const seqs = [];
  const sub = good.subscribe(json.id);
  good.on("message", (m) => {
    if (m.subscriptionId === sub) seqs.push(JSON.parse(Buffer.from(m.data.buffer, m.data.byteOffset, m.data.byteLength)).seq);
  });

  // Refused subscriptions: an error status each, the connection kept.
  const kept = await connect(port);
  await kept.inbox.op("advertise");
  kept.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 999 }] }));
  const unknown = await kept.inbox.op("status");
  assert.equal(unknown.level, 2);
  assert.match(unknown.message, /unknown channel 999/);
  kept.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: json.id }] }));
  kept.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: json.id }] }));
  const reused = await kept.inbox.op("status");
  assert.equal(reused.level, 2);
  assert.match(reused.message, /subscription 1: id already in use/);

  probe.send("publish");
  await withTimeout(new Promise((resolve) => {
    const poll = () => (seqs.length >= 10 ? resolve() : setTimeout(poll, 20));
    poll();
  }), 20000, "the first messages");

  let lastClose = 0;
  for (const c of CASES) {
    const bad = await connect(port);
    await bad.inbox.op("serverInfo");
    await bad.inbox.op("advertise");
    const gone = closed(bad);
    bad.send(c.frame);
    const { code, reason } = await gone;
    console.log(`${c.name}: closed with ${code} "${reason}"`);
    assert.equal(code, c.code, c.name);
    assert.match(reason, c.reason, c.name);
    lastClose = seqs.length;
  }

  const published = await probe.next("published", 60000);
  assert.equal(published.count, COUNT);
  await withTimeout(new Promise((resolve) => {
    const poll = () => (seqs.length >= COUNT ? resolve() : setTimeout(poll, 20));
    poll();
  }), 20000, "every message on the good client");
  console.log(`the good client had ${lastClose} of ${COUNT} messages when the last bad client ` +
              "was closed, and got them all");
  assert.ok(lastClose < COUNT, "publishing went on after the bad clients were closed");
  assert.deepEqual(seqs, [...Array(COUNT).keys()], "every message, in order");

  // The kept client is still connected and got messages on its subscription.
  const fromKept = await kept.inbox.next((m) => m.binary, "a message on the kept client");
  assert.equal(fromKept.data.readUInt32LE(1), 1, "its subscription id");
  const stats = await probe.command("stats", "stats");
  assert.equal(stats.clients.length, 2, `only the good and the kept client: ${JSON.stringify(stats)}`);
  assert.equal(statsOf(stats, ws).dropped, 0);
  assert.ok(statsOf(stats, kept));

  const exit = await probe.stop();
  assert.equal(exit.code, 0, `probe exit (stderr: ${probe.stderr()})`);
  kept.terminate();
}

run(main);
