// SPDX-License-Identifier: Apache-2.0
// A stand-in for shoal-view in the page's tests: one HTTP port serving the
// page's files (agents/view/web) and the Foxglove WebSocket protocol through
// the protocol's reference server (@foxglove/ws-protocol's FoxgloveServer on
// a ws WebSocketServer), with the three view channels and a synthetic run:
// 4 drones on circles, a frame every 50 ms (10 steps of 0.01 s), drone 3 lost
// when the test says so. GET /api/replay answers 404 until setReplay() gives
// it a replay state to answer with.
//
// Coordinates as in the view JSON: NED, x north, y east [m], psi clockwise
// from north [rad].
import {readFile} from 'node:fs/promises';
import http from 'node:http';
import path from 'node:path';
import wsProtocol from '@foxglove/ws-protocol';  // CommonJS: no named exports
import {WebSocketServer} from 'ws';

const {FoxgloveServer} = wsProtocol;

const CONTENT_TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
};
const FRAME_MS = 50;  // wall time between frames
const STEPS_PER_FRAME = 10;
const DT = 0.01;  // [s] per step
const D_IN = 0.5;  // [m]

export const SCENE = {
  run_id: '0x7', scenario: 'synthetic-circles', dt: DT, steps: 36000, d_in: D_IN,
  leader: 1, drones: [1, 2, 3, 4],
  obstacles: [{x: 0, y: 0, r: 1.5}, {x: 9, y: -9, r: 1}],
  walls: [{x0: -12, y0: -12, x1: -12, y1: 12}, {x0: 12, y0: -12, x1: 12, y1: 12}],
  path: [[-10, -10], [0, -8], [10, 10]],
  bounds: {xmin: -12, xmax: 12, ymin: -12, ymax: 12},
};

// Drone `id` at run time t [s]: on a circle of radius 6 m about the origin,
// anticlockwise seen from above (psi decreasing), drones 1-2 0.8 m apart
// along it, 3-4 0.4 m (below d_in); drone 4 on a circle of its own radius.
function dronePose(id, t) {
  const omega = 0.25;  // [rad/s]
  const r = id === 4 ? 6.4 : 6;
  const phase = {1: 0, 2: -0.8 / 6, 3: Math.PI, 4: Math.PI}[id];
  const a = omega * t + phase;  // angle from north, anticlockwise
  const x = r * Math.cos(a);
  const y = -r * Math.sin(a);
  // Velocity (dx/dt, dy/dt) = r omega (-sin a, -cos a): heading atan2(dy, dx).
  const psi = Math.atan2(-Math.cos(a), -Math.sin(a));
  return {x, y, psi, u: r * omega};
}

// The frame of `step` with `lost` (a set of ids) lost.
export function makeFrame(step, lost) {
  const t = step * DT;
  const drones = SCENE.drones.map((id) => {
    const p = dronePose(id, t);
    const leader = dronePose(1, t);
    return {
      id, x: p.x, y: p.y, z: 0, psi: p.psi, u: p.u,
      slot: id === 1 ? null : {x: leader.x - 0.8 * id, y: leader.y + 0.3},
      mode: lost.has(id) ? 'lost' : id === 1 ? 'leading' : 'armed',
      leading: id === 1,
    };
  });
  const pairs = [];
  for (let i = 0; i < drones.length; i++) {
    for (let j = i + 1; j < drones.length; j++) {
      const d = Math.hypot(drones[i].x - drones[j].x, drones[i].y - drones[j].y);
      if (d < 3 * D_IN) pairs.push({a: drones[i].id, b: drones[j].id, d});
    }
  }
  pairs.sort((p, q) => p.d - q.d);
  return {
    run_id: SCENE.run_id, t, step, steps: SCENE.steps, state: 'running', drones, pairs,
    min_pair: pairs[0] || null, misses: 0, lost: lost.size,
  };
}

// foxglove.Log at run time t [s].
export function makeEvent(t, message, level = 2) {
  const sec = Math.floor(t);
  return {timestamp: {sec, nsec: Math.round((t - sec) * 1e9)}, level, message, name: 'shoal',
          file: '', line: 0};
}

const encode = (value) => new TextEncoder().encode(JSON.stringify(value));

// Serves `webDir` and the synthetic run on 127.0.0.1:`port` (0: any free
// port). Resolves with the server's handle (see the return below).
export async function startFakeView({webDir, port = 0}) {
  const foxglove = new FoxgloveServer({name: 'fake shoal-view'});
  const channel = (topic, schemaName) => foxglove.addChannel({
    topic, encoding: 'json', schemaName, schemaEncoding: 'jsonschema', schema: '{}'});
  const channels = {
    scene: channel('/shoal/view/scene', 'shoal.ViewScene'),
    frame: channel('/shoal/view/frame', 'shoal.ViewFrame'),
    events: channel('/shoal/events', 'foxglove.Log'),
  };
  const run = {step: 0, lost: new Set()};
  const replay = {state: null, requests: []};
  let refusing = false;
  const now = () => BigInt(run.step) * BigInt(DT * 1e9);
  const publish = (ch, value) => foxglove.sendMessage(ch, now(), encode(value));
  foxglove.on('error', (err) => console.error(`fake view: client message: ${err.message}`));
  foxglove.on('subscribe', (ch) => {
    if (ch === channels.events) publish(channels.events, makeEvent(run.step * DT, 'run 7 started'));
  });

  const httpServer = http.createServer((req, res) => serveHttp(req, res, webDir, replay));
  const wss = new WebSocketServer({
    noServer: true,
    handleProtocols: (protocols) => foxglove.handleProtocols(protocols),
  });
  httpServer.on('upgrade', (req, socket, head) => {
    if (refusing) {
      socket.destroy();
      return;
    }
    wss.handleUpgrade(req, socket, head, (ws) => {
      foxglove.handleConnection(ws, `${req.socket.remoteAddress}:${req.socket.remotePort}`);
      resendSceneOnSubscribe(ws, channels.scene, () => publish(channels.scene, SCENE));
    });
  });
  const timer = setInterval(() => {
    run.step += STEPS_PER_FRAME;
    publish(channels.frame, makeFrame(run.step, run.lost));
  }, FRAME_MS);
  await new Promise((resolve, reject) => {
    httpServer.once('error', reject);
    httpServer.listen(port, '127.0.0.1', resolve);
  });
  const url = `http://127.0.0.1:${httpServer.address().port}/`;

  return {
    url,
    channels,
    replayRequests: replay.requests,  // the query strings of GET /api/replay?...
    step: () => run.step,
    // Drone `id` lost from the next frame on, with its event.
    lose(id) {
      run.lost.add(id);
      publish(channels.events, makeEvent(run.step * DT, `drone ${id} lost`, 3));
    },
    event: (message, level) => publish(channels.events, makeEvent(run.step * DT, message, level)),
    // Raw payload bytes on one of `channels`.
    publishRaw: (ch, bytes) => foxglove.sendMessage(ch, now(), bytes),
    // {playing, speed, t, end}: GET /api/replay answers it (null: 404).
    setReplay(state) {
      replay.state = state;
    },
    // While true, WebSocket upgrades are refused and open clients closed.
    refuse(on) {
      refusing = on;
      if (on) for (const ws of wss.clients) ws.terminate();
    },
    async close() {
      clearInterval(timer);
      for (const ws of wss.clients) ws.terminate();
      wss.close();
      httpServer.closeAllConnections();
      await new Promise((resolve) => httpServer.close(resolve));
    },
  };
}

// The latched scene: sent again once a client's subscribe for the scene
// channel has been handled (the reference server only reports a channel's
// first subscriber; this listener runs after its own, so the subscription
// exists). It goes to every scene subscriber, which is harmless: the scene
// does not change during a run.
function resendSceneOnSubscribe(ws, sceneChannel, send) {
  ws.on('message', (data, isBinary) => {
    if (isBinary) return;
    let msg;
    try {
      msg = JSON.parse(String(data));
    } catch {
      return;  // the reference server reports it
    }
    if (msg.op === 'subscribe' && Array.isArray(msg.subscriptions) &&
        msg.subscriptions.some((s) => s.channelId === sceneChannel)) {
      send();
    }
  });
}

// The page's files, and GET /api/replay[?play=0|1&speed=X].
async function serveHttp(req, res, webDir, replay) {
  const url = new URL(req.url, 'http://localhost');
  if (url.pathname === '/api/replay') {
    if (!replay.state) {
      res.writeHead(404).end('no replay');
      return;
    }
    if (url.search) {
      replay.requests.push(url.search);
      const play = url.searchParams.get('play');
      const speed = Number(url.searchParams.get('speed'));
      if (play !== null) replay.state.playing = play === '1';
      if (Number.isFinite(speed) && speed > 0) replay.state.speed = speed;
    }
    res.writeHead(200, {'content-type': 'application/json'}).end(JSON.stringify(replay.state));
    return;
  }
  const name = url.pathname === '/' ? 'index.html' : url.pathname.slice(1);
  const type = CONTENT_TYPES[path.extname(name)];
  if (!type || name.includes('/') || name.startsWith('.')) {
    res.writeHead(404).end('not found');
    return;
  }
  try {
    const body = await readFile(path.join(webDir, name));
    res.writeHead(200, {'content-type': type}).end(body);
  } catch {
    res.writeHead(404).end('not found');
  }
}
