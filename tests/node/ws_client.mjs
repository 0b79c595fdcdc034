// SPDX-License-Identifier: Apache-2.0
// The Foxglove WebSocket server (agents/view/foxglove_server) against the
// protocol's own client, FoxgloveClient of @foxglove/ws-protocol over ws,
// through the probe (tests/view/foxglove_probe.cpp):
//  - serverInfo first, then advertise with every channel and its schema;
//  - a subscriber gets the latched message at once, then every published
//    message in order, with strictly increasing timestamps and its payload;
//  - a second client that never reads (its socket paused) loses messages,
//    counted by the server, while the first one gets every message and the
//    probe publishes all of them (its own count);
//  - unadvertise reaches the client and ends its subscription;
//  - with the stuck client still connected, the server stops promptly and
//    the reading client gets the going-away close (1001).
import assert from "node:assert/strict";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

import { checkBlob, closed, connect, run, startProbe, statsOf, withTimeout } from "./probe.mjs";

const { FoxgloveClient } = wsProtocol;

// 32 MiB to each client: far more than the stuck client's socket buffers
// (about 8 MiB on loopback here) and its 4 MiB queue take, at a rate a reading
// client keeps up with easily (its queue holds 1.3 s of it).
const COUNT = 1000;
const RATE = 100;
const SIZE = 32 * 1024;
const PERIOD_NS = 1000000000n / BigInt(RATE);

/// Resolves once `cond()` holds (checked every 20 ms).
function until(cond, ms, what) {
  return withTimeout(
    new Promise((resolve) => {
      const poll = () => (cond() ? resolve() : setTimeout(poll, 20));
      poll();
    }),
    ms,
    what,
  );
}

/// The FoxgloveClient and what it received, in order.
function reader(port) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const r = { ws, client, order: [], info: null, channels: [], statuses: [], errors: [],
              unadvertised: [], messages: new Map() };
  client.on("serverInfo", (m) => {
    r.order.push("serverInfo");
    r.info = m;
  });
  client.on("advertise", (channels) => {
    r.order.push("advertise");
    r.channels.push(...channels);
  });
  client.on("unadvertise", (ids) => r.unadvertised.push(...ids));
  client.on("status", (s) => r.statuses.push(s));
  client.on("error", (e) => r.errors.push(e));
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    if (!r.messages.has(subscriptionId)) r.messages.set(subscriptionId, []);
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    r.messages.get(subscriptionId).push({ timestamp, bytes: Uint8Array.from(bytes) });
  });
  return r;
}

function checkAdvertised(channels) {
  const byTopic = new Map(channels.map((c) => [c.topic, c]));
  assert.deepEqual([...byTopic.keys()].sort(), ["/probe/cdr", "/probe/json", "/probe/latched"]);
  const json = byTopic.get("/probe/json");
  assert.equal(json.encoding, "json");
  assert.equal(json.schemaName, "probe.Counter");
  assert.equal(json.schemaEncoding, "jsonschema");
  assert.equal(JSON.parse(json.schema).properties.seq.type, "integer");
  const cdr = byTopic.get("/probe/cdr");
  assert.equal(cdr.encoding, "cdr");
  assert.equal(cdr.schemaName, "probe::Blob");
  assert.equal(cdr.schemaEncoding, "omgidl");
  assert.match(cdr.schema, /struct Blob \{ uint32 seq; sequence<uint8> data; \};/);
  assert.equal(new Set(channels.map((c) => c.id)).size, 3, "channel ids are unique");
  return byTopic;
}

/// Every published message, in order: message i at 1 s + i / RATE.
function checkStream(list, check) {
  assert.equal(list.length, COUNT, "every published message arrived");
  list.forEach((m, i) => {
    assert.equal(m.timestamp, 1000000000n + BigInt(i) * PERIOD_NS, `timestamp of message ${i}`);
    if (i > 0) assert.ok(m.timestamp > list[i - 1].timestamp, "strictly increasing timestamps");
    const fault = check(m.bytes, i);
    assert.equal(fault, null, `payload of message ${i}: ${fault}`);
  });
}

/// The stuck client: subscribes to json and cdr, then stops reading.
async function stuckClient(port, byTopic) {
  const ws = await connect(port);
  await ws.inbox.op("serverInfo");
  await ws.inbox.op("advertise");
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: [
    { id: 0, channelId: byTopic.get("/probe/json").id },
    { id: 1, channelId: byTopic.get("/probe/cdr").id }] }));
  ws._socket.pause();
  return ws;
}

async function main() {
  const probe = startProbe(["--port", "0", "--count", String(COUNT), "--rate", String(RATE),
                            "--size", String(SIZE), "--time-limit", "150"]);
  const port = await probe.port();
  const good = reader(port);
  await until(() => good.order.length >= 2, 10000, "serverInfo and advertise");
  assert.deepEqual(good.order.slice(0, 2), ["serverInfo", "advertise"]);
  assert.equal(good.info.name, "foxglove_probe");
  assert.deepEqual(good.info.capabilities, []);
  assert.deepEqual(good.info.supportedEncodings, []);
  assert.deepEqual(good.info.metadata, {});
  assert.ok(good.info.sessionId.length > 0, "a session id");
  const byTopic = checkAdvertised(good.channels);

  const sub = {};
  for (const topic of byTopic.keys()) sub[topic] = good.client.subscribe(byTopic.get(topic).id);
  // The latched message comes right after subscribing, before any publish.
  await until(() => good.messages.get(sub["/probe/latched"])?.length === 1, 10000, "latched");
  const latched = good.messages.get(sub["/probe/latched"])[0];
  assert.equal(latched.timestamp, 1000000000n);
  assert.deepEqual(JSON.parse(Buffer.from(latched.bytes)), { scene: "probe" });

  const stuck = await stuckClient(port, byTopic);
  let stats;
  for (let tries = 0; ; ++tries) {
    stats = await probe.command("stats", "stats");
    if (statsOf(stats, stuck)?.subscriptions === 2 && statsOf(stats, good.ws)?.subscriptions === 3) break;
    assert.ok(tries < 100, `subscriptions not in effect: ${JSON.stringify(stats)}`);
    await new Promise((resolve) => setTimeout(resolve, 50));
  }

  const published = await probe.command("publish", "published", 60000);
  console.log(`published ${published.count} in ${published.elapsed_ms.toFixed(0)} ms ` +
              `(nominal ${published.nominal_ms.toFixed(0)} ms); the two Publish calls of a ` +
              `message took ${published.publish_p50_us.toFixed(0)} us (median), ` +
              `${published.publish_p99_us.toFixed(0)} us (p99), ` +
              `${published.publish_max_us.toFixed(0)} us (max); dropped ${published.dropped}`);
  assert.equal(published.count, COUNT, "the probe published every message");
  // Its schedule is absolute (message i at start + i / RATE): a loop held up
  // by a Publish would end late by the sum of the holds, an unhindered one
  // only by the lateness of its last wake-up.
  assert.ok(published.elapsed_ms < published.nominal_ms + 1000, "the probe kept its schedule");

  await until(() => (good.messages.get(sub["/probe/cdr"])?.length ?? 0) >= COUNT &&
                    (good.messages.get(sub["/probe/json"])?.length ?? 0) >= COUNT,
              30000, "the reading client's messages");
  checkStream(good.messages.get(sub["/probe/json"]), (bytes, i) => {
    const seq = JSON.parse(Buffer.from(bytes)).seq;
    return seq === i ? null : `seq ${seq}`;
  });
  checkStream(good.messages.get(sub["/probe/cdr"]), (bytes, i) => checkBlob(bytes, i, SIZE));

  // The server counts a frame as sent once its write completed, which may
  // be a moment after the client has it.
  for (let tries = 0; ; ++tries) {
    stats = await probe.command("stats", "stats");
    if (statsOf(stats, good.ws).sent === 2 * COUNT + 1 || tries >= 100) break;
    await new Promise((resolve) => setTimeout(resolve, 50));
  }
  const goodStats = statsOf(stats, good.ws);
  const stuckStats = statsOf(stats, stuck);
  console.log(`reading client: ${JSON.stringify(goodStats)}; stuck client: ${JSON.stringify(stuckStats)}`);
  assert.equal(goodStats.dropped, 0, "the reading client lost nothing");
  assert.equal(goodStats.sent, 2 * COUNT + 1);
  assert.ok(stuckStats.dropped > 0, "the stuck client lost messages");
  assert.ok(stuckStats.queued_bytes <= 4 * 1024 * 1024 + SIZE + 13, "its queue stayed in budget");
  assert.equal(stats.dropped, stuckStats.dropped, "dropped() counts the stuck client's losses");
  assert.deepEqual(good.statuses, []);
  assert.deepEqual(good.errors, []);

  const gone = await probe.command("unadvertise", "unadvertised");
  assert.equal(gone.channel, byTopic.get("/probe/cdr").id);
  await until(() => good.unadvertised.length === 1, 10000, "unadvertise");
  assert.deepEqual(good.unadvertised, [gone.channel]);
  stats = await probe.command("stats", "stats");
  assert.equal(statsOf(stats, good.ws).subscriptions, 2, "the subscription ended with it");

  const goodClosed = closed(good.ws);
  const exit = await probe.stop();
  const stopped = await probe.next("stopped");
  console.log(`server stopped in ${stopped.stop_ms.toFixed(0)} ms with the stuck client connected`);
  assert.equal(exit.code, 0, `probe exit (stderr: ${probe.stderr()})`);
  assert.ok(stopped.stop_ms < 5000, "the server stopped promptly");
  const close = await goodClosed;
  assert.equal(close.code, 1001);
  assert.equal(close.reason, "server stopping");
  stuck.terminate();
}

run(main);
