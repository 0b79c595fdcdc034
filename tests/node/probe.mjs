// SPDX-License-Identifier: Apache-2.0
// What the node tests of the Foxglove WebSocket server share: the probe
// process (tests/view/foxglove_probe.cpp) and its stdout lines, WebSocket
// clients, time-outs.
import { spawn } from "node:child_process";
import readline from "node:readline";
import WebSocket from "ws";

export const SUBPROTOCOL = "foxglove.websocket.v1";

/// `promise`, or a rejection naming `what` after `ms`.
export function withTimeout(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`timed out after ${ms} ms: ${what}`)), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

/// Runs a test's main: prints the failure and exits 1 on any error.
export function run(main) {
  main().then(
    () => process.exit(0),
    (error) => {
      console.error(`FAIL: ${error.stack ?? error}`);
      process.exit(1);
    },
  );
}

/// Starts the probe with `args`; its stdout lines (JSON after the first,
/// "listening PORT") are taken with next().
export function startProbe(args) {
  const path = process.env.SHOAL_FOXGLOVE_PROBE;
  if (!path) throw new Error("SHOAL_FOXGLOVE_PROBE is not set (the foxglove_probe binary)");
  const child = spawn(path, args, { stdio: ["pipe", "pipe", "pipe"] });
  let stderr = "";
  child.stderr.on("data", (d) => {
    stderr += d;
  });
  const lines = [];
  const waiters = [];
  readline.createInterface({ input: child.stdout }).on("line", (line) => {
    const waiter = waiters.findIndex((w) => w.match(line));
    if (waiter >= 0) waiters.splice(waiter, 1)[0].resolve(line);
    else lines.push(line);
  });
  const exited = new Promise((resolve) => {
    // "close", not "exit": stdout and stderr are read to their end by then.
    child.on("close", (code, signal) => resolve({ code, signal }));
  });
  const take = (match, what, ms = 30000) => {
    const i = lines.findIndex(match);
    if (i >= 0) return Promise.resolve(lines.splice(i, 1)[0]);
    const line = new Promise((resolve) => waiters.push({ match, resolve }));
    return withTimeout(line, ms, `probe line ${what} (stderr: ${stderr})`);
  };
  const event = (name) => (line) => line.startsWith("{") && JSON.parse(line).event === name;
  return {
    child,
    exited,
    stderr: () => stderr,
    async port() {
      const line = await take((l) => l.startsWith("listening "), "listening");
      return Number(line.split(" ")[1]);
    },
    /// The next {"event": name, ...} line, parsed.
    async next(name, ms) {
      return JSON.parse(await take(event(name), name, ms));
    },
    send(command) {
      child.stdin.write(`${command}\n`);
    },
    async command(command, reply, ms) {
      this.send(command);
      return this.next(reply, ms);
    },
    /// Closes stdin: the probe stops its server and exits.
    async stop(ms = 15000) {
      child.stdin.end();
      return withTimeout(exited, ms, "probe exit after stdin closed");
    },
  };
}

/// Every message a WebSocket receives, from its creation on (two frames
/// in one TCP segment arrive in one go: a listener added after the first
/// would miss the second).
export class Inbox {
  constructor(ws) {
    this.messages = [];
    this.waiters = [];
    ws.on("message", (data, isBinary) => {
      const m = isBinary ? { binary: true, data } : { binary: false, json: JSON.parse(data) };
      const i = this.waiters.findIndex((w) => w.match(m));
      if (i >= 0) this.waiters.splice(i, 1)[0].resolve(m);
      else this.messages.push(m);
    });
  }

  /// The next message matching `match` (the oldest not taken yet).
  next(match, what, ms = 10000) {
    const i = this.messages.findIndex(match);
    if (i >= 0) return Promise.resolve(this.messages.splice(i, 1)[0]);
    return withTimeout(new Promise((resolve) => this.waiters.push({ match, resolve })), ms, what);
  }

  /// The next text message's JSON, of op `op`.
  async op(op, ms) {
    return (await this.next((m) => !m.binary && m.json.op === op, `op ${op}`, ms)).json;
  }
}

/// A raw WebSocket client offering the subprotocol, with its inbox
/// (ws.inbox); resolves once open.
export function connect(port, protocols = [SUBPROTOCOL]) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}`, protocols);
  ws.inbox = new Inbox(ws);
  return withTimeout(
    new Promise((resolve, reject) => {
      ws.once("open", () => resolve(ws));
      ws.once("error", reject);
    }),
    10000,
    "WebSocket open",
  );
}

/// The {code, reason} the server closes `ws` with.
export function closed(ws, ms = 10000) {
  return withTimeout(
    new Promise((resolve) => {
      ws.once("close", (code, reason) => resolve({ code, reason: reason.toString() }));
    }),
    ms,
    "the server's close",
  );
}

/// The probe's stats entry for the client whose local port is `ws`'s.
export function statsOf(stats, ws) {
  const local = `127.0.0.1:${ws._socket.localPort}`;
  return stats.clients.find((c) => c.remote === local);
}

/// Checks a /probe/cdr payload: CDR header, seq, length, data[k] = (seq + k) mod 256.
export function checkBlob(bytes, seq, size) {
  if (bytes.length !== size) return `size ${bytes.length}, expected ${size}`;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, false) !== 0x00010000) return "not a little-endian CDR header";
  if (view.getUint32(4, true) !== seq) return `seq ${view.getUint32(4, true)}, expected ${seq}`;
  const n = view.getUint32(8, true);
  if (n !== size - 12) return `sequence length ${n}`;
  for (let k = 0; k < n; ++k) {
    if (bytes[12 + k] !== ((seq + k) & 0xff)) return `data[${k}] = ${bytes[12 + k]}`;
  }
  return null;
}
