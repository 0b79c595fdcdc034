// SPDX-License-Identifier: Apache-2.0
// Plain HTTP on the Foxglove WebSocket port (agents/view/foxglove_server):
// GET / returns the page the probe gave the server, other paths of the page
// their files, /api/ goes to the handler, anything else is 404; HEAD has no
// body, POST is 405; a WebSocket upgrade without the foxglove.websocket.v1
// subprotocol is refused with 400, one with it gets it back.
import assert from "node:assert/strict";
import WebSocket from "ws";

import { SUBPROTOCOL, connect, run, startProbe, withTimeout } from "./probe.mjs";

const PAGE = "<!doctype html><title>foxglove probe</title><p>probe page</p>\n";

/// The HTTP status a WebSocket upgrade offering `protocols` is refused with.
function refusal(port, protocols) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}`, protocols);
  return withTimeout(new Promise((resolve, reject) => {
    ws.once("unexpected-response", (req, res) => {
      resolve(res.statusCode);
      req.destroy();
    });
    ws.once("open", () => reject(new Error(`upgrade offering [${protocols}] was accepted`)));
  }), 10000, "the upgrade's refusal");
}

async function main() {
  const probe = startProbe(["--port", "0"]);
  const port = await probe.port();
  const base = `http://127.0.0.1:${port}`;

  const root = await fetch(`${base}/`);
  assert.equal(root.status, 200);
  assert.equal(root.headers.get("content-type"), "text/html; charset=utf-8");
  assert.equal(await root.text(), PAGE);
  const css = await fetch(`${base}/probe.css?v=1`);
  assert.equal(css.status, 200);
  assert.equal(css.headers.get("content-type"), "text/css");
  assert.match(await css.text(), /teal/);

  const nope = await fetch(`${base}/nope`);
  assert.equal(nope.status, 404);
  assert.equal(await nope.text(), "not found: /nope\n");

  const echo = await fetch(`${base}/api/echo?play=1&speed=2`);
  assert.equal(echo.status, 200);
  assert.equal(echo.headers.get("content-type"), "application/json");
  assert.deepEqual(await echo.json(), { target: "/api/echo?play=1&speed=2" });
  assert.equal((await fetch(`${base}/api/other`)).status, 404);

  const head = await fetch(`${base}/`, { method: "HEAD" });
  assert.equal(head.status, 200);
  assert.equal(head.headers.get("content-length"), String(PAGE.length));
  assert.equal(await head.text(), "");
  const post = await fetch(`${base}/`, { method: "POST", body: "x" });
  assert.equal(post.status, 405);
  assert.equal(post.headers.get("allow"), "GET, HEAD");

  assert.equal(await refusal(port, []), 400);
  assert.equal(await refusal(port, ["chat"]), 400);
  const ws = await connect(port, ["chat", SUBPROTOCOL]);
  assert.equal(ws.protocol, SUBPROTOCOL);
  assert.equal((await ws.inbox.op("serverInfo")).name, "foxglove_probe");
  ws.close();
  console.log("page, 404, /api/, HEAD, 405 and the subprotocol check as expected");

  const exit = await probe.stop();
  assert.equal(exit.code, 0, `probe exit (stderr: ${probe.stderr()})`);
}

run(main);
