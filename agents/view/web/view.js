// SPDX-License-Identifier: Apache-2.0
// shoal-view's built-in page: follows a run over the Foxglove WebSocket
// protocol (subprotocol foxglove.websocket.v1) of the server that serves it,
// and draws it.
//
// Channels (JSON, "View JSON" of the view model): /shoal/view/scene (the
// static geometry, sent again to every new subscriber), /shoal/view/frame
// (every drone's pose, mode and slot, the close pairs; every 10 steps and on
// every status change), /shoal/events (foxglove.Log).
//
// Frames: the run's coordinates are NED, x north, y east [m], psi the heading
// clockwise from north [rad]. The map is drawn north up: screen right = east
// (y), screen up = north (x).
//
// A message that cannot be read (bad UTF-8 or JSON, a missing or mistyped
// field) is skipped and counted ("bad frames: N", its reason in the tooltip
// and the console); it never stops the page. The latest state of every drone
// is also kept in the DOM (#drones > .drone[data-id], #step, #conn) for
// scripts and tests.
'use strict';

(() => {
  const SUBPROTOCOL = 'foxglove.websocket.v1';
  const TOPICS = {
    scene: '/shoal/view/scene',
    frame: '/shoal/view/frame',
    events: '/shoal/events',
  };
  const OP_MESSAGE_DATA = 0x01;  // binary server opcode: u32 LE subscription, u64 LE time [ns]
  const MESSAGE_DATA_HEADER = 13;  // bytes before the payload
  const TRAIL_S = 30;  // trail length [s of run time]
  const MAX_EVENTS = 50;
  const RECONNECT_MS = 2000;  // wait before connecting again after a close
  const REPLAY_POLL_MS = 1000;  // refresh of the replay position while replaying
  const PAIR_RANGE = 3;  // pairs drawn when closer than PAIR_RANGE * d_in
  // Marker colour of each drone mode (DroneStatus modes as the view model names them).
  const MODE_COLOURS = {
    starting: '#9aa5b1',
    ready: '#4ea8de',
    armed: '#2a9d8f',
    leading: '#e9a23b',
    stale: '#e9c46a',
    failsafe: '#f4722b',
    disarmed: '#6c757d',
    lost: '#d62828',
    done: '#5e60ce',
  };
  const UNKNOWN_MODE_COLOUR = '#ff00ff';

  const state = {
    conn: 'connecting',  // connecting | live | replay | disconnected
    socket: null,
    serverName: '',
    channels: new Map(),  // advertised channel id -> topic (ours only)
    subscriptions: new Map(),  // our subscription id -> topic
    subscribed: new Map(),  // channel id -> our subscription id
    nextSubscription: 0,
    replay: null,  // the last GET /api/replay answer; null: the server does not replay
    replayTimer: null,
    scene: null,
    frame: null,
    trails: new Map(),  // drone id -> [{t [s], x [m], y [m]}], oldest first
    events: [],  // newest first, at most MAX_EVENTS
    bad: 0,
    drawPending: false,
  };

  const $ = (id) => document.getElementById(id);

  // ---------------------------------------------------------------- decode

  const utf8 = new TextDecoder('utf-8', {fatal: true});

  // A binary server message -> {op, subscription, timeNs, payload}; throws
  // when a messageData is shorter than its header.
  function decodeBinary(buffer) {
    if (buffer.byteLength < 1) throw new Error('empty binary message');
    const view = new DataView(buffer);
    const op = view.getUint8(0);
    if (op !== OP_MESSAGE_DATA) return {op};
    if (buffer.byteLength < MESSAGE_DATA_HEADER) {
      throw new Error(`messageData of ${buffer.byteLength} bytes (its header is 13)`);
    }
    return {
      op,
      subscription: view.getUint32(1, true),
      timeNs: view.getBigUint64(5, true),
      payload: new Uint8Array(buffer, MESSAGE_DATA_HEADER),
    };
  }

  // UTF-8 JSON bytes -> value; throws on bad UTF-8 or JSON.
  function parsePayload(bytes) {
    return JSON.parse(utf8.decode(bytes));
  }

  function need(ok, what) {
    if (!ok) throw new Error(what);
  }
  const isObject = (v) => typeof v === 'object' && v !== null && !Array.isArray(v);
  const isNumber = (v) => typeof v === 'number' && Number.isFinite(v);
  const absent = (v) => v === undefined || v === null;

  function num(obj, key, where) {
    need(isNumber(obj[key]), `${where}.${key} is not a finite number`);
    return obj[key];
  }
  // An optional number: `fallback` when absent or null.
  function optNum(obj, key, where, fallback) {
    return absent(obj[key]) ? fallback : num(obj, key, where);
  }
  // The run's 64-bit id travels as text ("0x…"): a JavaScript number would round it.
  function str(obj, key, where) {
    need(typeof obj[key] === 'string', `${where}.${key} is not a string`);
    return obj[key];
  }
  function optStr(obj, key, where, fallback) {
    return absent(obj[key]) ? fallback : str(obj, key, where);
  }
  function list(obj, key, where) {
    if (absent(obj[key])) return [];
    need(Array.isArray(obj[key]), `${where}.${key} is not an array`);
    return obj[key];
  }
  function record(v, where) {
    need(isObject(v), `${where} is not an object`);
    return v;
  }

  // /shoal/view/scene JSON -> scene (obstacles, walls and path default to none).
  function readScene(json) {
    const s = record(json, 'scene');
    const b = record(s.bounds, 'scene.bounds');
    const bounds = {
      xmin: num(b, 'xmin', 'scene.bounds'), xmax: num(b, 'xmax', 'scene.bounds'),
      ymin: num(b, 'ymin', 'scene.bounds'), ymax: num(b, 'ymax', 'scene.bounds'),
    };
    return {
      run_id: str(s, 'run_id', 'scene'),
      scenario: typeof s.scenario === 'string' ? s.scenario : '',
      steps: optNum(s, 'steps', 'scene', null),
      d_in: num(s, 'd_in', 'scene'),
      leader: optNum(s, 'leader', 'scene', null),
      bounds,
      obstacles: list(s, 'obstacles', 'scene').map((o, i) => {
        const w = `scene.obstacles[${i}]`;
        record(o, w);
        return {x: num(o, 'x', w), y: num(o, 'y', w), r: num(o, 'r', w)};
      }),
      walls: list(s, 'walls', 'scene').map((o, i) => {
        const w = `scene.walls[${i}]`;
        record(o, w);
        return {x0: num(o, 'x0', w), y0: num(o, 'y0', w), x1: num(o, 'x1', w), y1: num(o, 'y1', w)};
      }),
      path: list(s, 'path', 'scene').map((p, i) => {
        need(Array.isArray(p) && p.length >= 2 && isNumber(p[0]) && isNumber(p[1]),
             `scene.path[${i}] is not [x, y]`);
        return {x: p[0], y: p[1]};
      }),
    };
  }

  function readDrone(d, where) {
    record(d, where);
    need(typeof d.mode === 'string', `${where}.mode is not a string`);
    let slot = null;
    if (!absent(d.slot)) {
      record(d.slot, `${where}.slot`);
      slot = {x: num(d.slot, 'x', `${where}.slot`), y: num(d.slot, 'y', `${where}.slot`)};
    }
    return {
      id: num(d, 'id', where), x: num(d, 'x', where), y: num(d, 'y', where),
      psi: num(d, 'psi', where), u: optNum(d, 'u', where, null),
      mode: d.mode, leading: d.leading === true, slot,
    };
  }

  function readPair(p, where) {
    record(p, where);
    return {a: num(p, 'a', where), b: num(p, 'b', where), d: num(p, 'd', where)};
  }

  // /shoal/view/frame JSON -> frame (t, step and the drones are required).
  function readFrame(json) {
    const f = record(json, 'frame');
    need(Array.isArray(f.drones), 'frame.drones is not an array');
    return {
      run_id: optStr(f, 'run_id', 'frame', null),
      t: num(f, 't', 'frame'),
      step: num(f, 'step', 'frame'),
      steps: optNum(f, 'steps', 'frame', null),
      state: typeof f.state === 'string' ? f.state : '',
      drones: f.drones.map((d, i) => readDrone(d, `frame.drones[${i}]`)),
      pairs: list(f, 'pairs', 'frame').map((p, i) => readPair(p, `frame.pairs[${i}]`)),
      min_pair: absent(f.min_pair) ? null : readPair(f.min_pair, 'frame.min_pair'),
      misses: optNum(f, 'misses', 'frame', null),
      lost: optNum(f, 'lost', 'frame', null),
    };
  }

  // foxglove.Log JSON -> {t [s], level, message}.
  function readEvent(json) {
    const e = record(json, 'event');
    need(typeof e.message === 'string', 'event.message is not a string');
    let t = null;
    if (!absent(e.timestamp)) {
      const ts = record(e.timestamp, 'event.timestamp');
      t = num(ts, 'sec', 'event.timestamp') + num(ts, 'nsec', 'event.timestamp') * 1e-9;
    }
    return {t, level: optNum(e, 'level', 'event', 0), message: e.message};
  }

  // GET /api/replay JSON -> {playing, speed, t [s], end [s]}.
  function readReplay(json) {
    const r = record(json, 'replay');
    need(typeof r.playing === 'boolean', 'replay.playing is not a boolean');
    return {playing: r.playing, speed: num(r, 'speed', 'replay'), t: num(r, 't', 'replay'),
            end: num(r, 'end', 'replay')};
  }

  // ----------------------------------------------------------------- state

  function countBad(reason) {
    state.bad += 1;
    const el = $('bad');
    el.textContent = `bad frames: ${state.bad}`;
    el.title = reason;
    el.classList.add('alarm');
    // The first few and then every 100th in the console.
    if (state.bad <= 3 || state.bad % 100 === 0) {
      console.warn(`shoal-view: skipped (${state.bad}): ${reason}`);
    }
  }

  function applyScene(scene) {
    if (state.scene && state.scene.run_id !== scene.run_id) state.trails.clear();
    state.scene = scene;
    renderPanel();
    scheduleDraw();
  }

  function applyFrame(frame) {
    const last = state.frame;
    // A new run, or a replay that went back: the trails are another run's.
    if (last && (last.run_id !== frame.run_id || frame.step < last.step)) state.trails.clear();
    state.frame = frame;
    extendTrails(frame);
    renderDroneState(frame);
    renderPanel();
    scheduleDraw();
  }

  // Appends each drone's position and drops points older than TRAIL_S.
  function extendTrails(frame) {
    for (const d of frame.drones) {
      if (!state.trails.has(d.id)) state.trails.set(d.id, []);
      state.trails.get(d.id).push({t: frame.t, x: d.x, y: d.y});
    }
    const oldest = frame.t - TRAIL_S;
    for (const [id, trail] of state.trails) {
      let keep = 0;
      while (keep < trail.length && trail[keep].t < oldest) keep += 1;
      if (keep === trail.length) state.trails.delete(id);
      else if (keep > 0) trail.splice(0, keep);
    }
  }

  function applyEvent(event) {
    state.events.unshift(event);
    state.events.length = Math.min(state.events.length, MAX_EVENTS);
    renderEvents();
  }

  // A message on one of our subscriptions.
  function onMessageData(msg) {
    const topic = state.subscriptions.get(msg.subscription);
    if (topic === undefined) return;  // dropped by an unadvertise on its way: not an error
    let value;
    try {
      const json = parsePayload(msg.payload);
      if (topic === TOPICS.scene) value = readScene(json);
      else if (topic === TOPICS.frame) value = readFrame(json);
      else value = readEvent(json);
    } catch (err) {
      countBad(`${topic}: ${err.message}`);
      return;
    }
    if (topic === TOPICS.scene) applyScene(value);
    else if (topic === TOPICS.frame) applyFrame(value);
    else applyEvent(value);
  }

  // ------------------------------------------------------------ connection

  function setConn(conn) {
    state.conn = conn;
    const el = $('conn');
    el.textContent = conn;
    el.className = `conn ${conn}`;
    el.title = state.serverName ? `server: ${state.serverName}` : 'connection to the server';
  }

  // "live" or "replay" once the server advertised its channels.
  function connectedState() {
    return state.replay ? 'replay' : 'live';
  }

  function connect() {
    state.channels.clear();
    state.subscriptions.clear();
    state.subscribed.clear();
    setConn('connecting');
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    let socket;
    try {
      socket = new WebSocket(`${scheme}://${location.host}/`, [SUBPROTOCOL]);
    } catch (err) {
      countBad(`cannot open the WebSocket: ${err.message}`);
      setConn('disconnected');
      setTimeout(connect, RECONNECT_MS);
      return;
    }
    socket.binaryType = 'arraybuffer';
    socket.onopen = () => {
      if (socket.protocol !== SUBPROTOCOL) {
        countBad(`server chose subprotocol '${socket.protocol}', not ${SUBPROTOCOL}`);
        socket.close();
        return;
      }
      pollReplay();
    };
    socket.onmessage = (event) => onSocketMessage(socket, event.data);
    socket.onclose = () => {
      if (state.socket !== socket) return;
      state.socket = null;
      setConn('disconnected');
      setTimeout(connect, RECONNECT_MS);
    };
    state.socket = socket;
  }

  function onSocketMessage(socket, data) {
    if (typeof data !== 'string') {
      let msg;
      try {
        msg = decodeBinary(data);
      } catch (err) {
        countBad(err.message);
        return;
      }
      if (msg.op === OP_MESSAGE_DATA) onMessageData(msg);
      return;  // other binary messages (time, service responses) are not used
    }
    let msg;
    try {
      msg = record(JSON.parse(data), 'server message');
    } catch (err) {
      countBad(`server text message: ${err.message}`);
      return;
    }
    if (msg.op === 'serverInfo') {
      state.serverName = typeof msg.name === 'string' ? msg.name : '';
    } else if (msg.op === 'advertise') {
      onAdvertise(socket, msg);
    } else if (msg.op === 'unadvertise') {
      onUnadvertise(msg);
    } else if (msg.op === 'status' && typeof msg.message === 'string') {
      applyEvent({t: null, level: msg.level === 2 ? 4 : msg.level === 1 ? 3 : 2,
                  message: `server: ${msg.message}`});
    }
  }

  // Subscribes to each of our topics among the advertised channels.
  function onAdvertise(socket, msg) {
    if (!Array.isArray(msg.channels)) {
      countBad('advertise: channels is not an array');
      return;
    }
    const wanted = Object.values(TOPICS);
    const subscriptions = [];
    for (const ch of msg.channels) {
      if (!isObject(ch) || !isNumber(ch.id) || !wanted.includes(ch.topic)) continue;
      if (ch.encoding !== 'json') {
        countBad(`advertise: ${ch.topic} has encoding '${ch.encoding}', not json`);
        continue;
      }
      if (state.subscribed.has(ch.id)) continue;
      const id = state.nextSubscription++;
      state.channels.set(ch.id, ch.topic);
      state.subscriptions.set(id, ch.topic);
      state.subscribed.set(ch.id, id);
      subscriptions.push({id, channelId: ch.id});
    }
    if (subscriptions.length > 0) socket.send(JSON.stringify({op: 'subscribe', subscriptions}));
    setConn(connectedState());
  }

  // The server dropped these channels and with them our subscriptions.
  function onUnadvertise(msg) {
    if (!Array.isArray(msg.channelIds)) return;
    for (const channel of msg.channelIds) {
      const id = state.subscribed.get(channel);
      if (id === undefined) continue;
      state.subscriptions.delete(id);
      state.subscribed.delete(channel);
      state.channels.delete(channel);
    }
  }

  // ---------------------------------------------------------------- replay

  // Asks the server for its replay state (`query`: "?play=1&speed=2", or ""
  // to only read it); a 404 means a live server: the controls are hidden.
  async function requestReplay(query) {
    let answer = null;
    try {
      const res = await fetch(`/api/replay${query}`, {cache: 'no-store'});
      if (res.ok) answer = readReplay(await res.json());
      else if (res.status !== 404) countBad(`/api/replay: HTTP ${res.status}`);
    } catch (err) {
      // fetch() rejects with a TypeError when the server cannot be reached:
      // the socket's close says so, and the next connection asks again.
      if (err instanceof TypeError) return;
      countBad(`/api/replay: ${err.message}`);
    }
    applyReplay(answer);
  }

  function pollReplay() {
    clearTimeout(state.replayTimer);
    requestReplay('').then(() => {
      if (state.replay && state.socket) state.replayTimer = setTimeout(pollReplay, REPLAY_POLL_MS);
    });
  }

  function applyReplay(replay) {
    state.replay = replay;
    $('replay').hidden = replay === null;
    if (state.conn === 'live' || state.conn === 'replay') setConn(connectedState());
    if (!replay) return;
    $('play').textContent = replay.playing ? 'pause' : 'play';
    const speed = $('speed');
    const value = String(replay.speed);
    // A speed given on the command line may be none of the menu's.
    if (![...speed.options].some((o) => o.value === value)) {
      speed.add(new Option(`${value}×`, value));
    }
    speed.value = value;
    $('replay-time').textContent = `${replay.t.toFixed(1)} / ${replay.end.toFixed(1)} s`;
  }

  function bindReplayControls() {
    $('play').addEventListener('click', () => {
      if (!state.replay) return;
      requestReplay(`?play=${state.replay.playing ? 0 : 1}&speed=${state.replay.speed}`);
    });
    $('speed').addEventListener('change', (event) => {
      if (!state.replay) return;
      requestReplay(`?play=${state.replay.playing ? 1 : 0}&speed=${event.target.value}`);
    });
  }

  // ------------------------------------------------------------------ draw

  function scheduleDraw() {
    if (state.drawPending) return;
    state.drawPending = true;
    requestAnimationFrame(() => {
      state.drawPending = false;
      draw();
    });
  }

  // The NED box to show: the scene's bounds, every drone and every slot.
  function extent() {
    const box = {xmin: Infinity, xmax: -Infinity, ymin: Infinity, ymax: -Infinity};
    const add = (x, y) => {
      box.xmin = Math.min(box.xmin, x); box.xmax = Math.max(box.xmax, x);
      box.ymin = Math.min(box.ymin, y); box.ymax = Math.max(box.ymax, y);
    };
    if (state.scene) {
      const b = state.scene.bounds;
      add(b.xmin, b.ymin);
      add(b.xmax, b.ymax);
    }
    for (const d of state.frame ? state.frame.drones : []) {
      add(d.x, d.y);
      if (d.slot) add(d.slot.x, d.slot.y);
    }
    if (!Number.isFinite(box.xmin)) return {xmin: -10, xmax: 10, ymin: -10, ymax: 10};
    return box;
  }

  // Screen mapping for a canvas of w x h CSS pixels: north up, east right,
  // the extent centred and fitted with `pad` pixels to spare.
  function fitView(w, h) {
    const pad = 30;
    const box = extent();
    const spanNorth = Math.max(box.xmax - box.xmin, 1);  // [m]
    const spanEast = Math.max(box.ymax - box.ymin, 1);
    // [px/m]
    const scale = Math.max(Math.min((w - 2 * pad) / spanEast, (h - 2 * pad) / spanNorth), 1e-6);
    const cx = (box.xmin + box.xmax) / 2;
    const cy = (box.ymin + box.ymax) / 2;
    return {
      scale,
      // NED (x north, y east) [m] -> canvas [px]
      at: (x, y) => [w / 2 + (y - cy) * scale, h / 2 - (x - cx) * scale],
    };
  }

  function draw() {
    const canvas = $('map');
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth;
    const h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
    }
    const ctx = canvas.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#0b2233';
    ctx.fillRect(0, 0, w, h);
    const view = fitView(w, h);
    if (state.scene) drawScene(ctx, view, state.scene);
    drawTrails(ctx, view);
    if (state.frame) {
      const byId = new Map(state.frame.drones.map((d) => [d.id, d]));
      drawPairs(ctx, view, state.frame.pairs, byId);
      for (const d of state.frame.drones) drawSlot(ctx, view, d);
      for (const d of state.frame.drones) drawDrone(ctx, view, d);
    }
    drawScaleBar(ctx, view, h);
  }

  function drawScene(ctx, view, scene) {
    if (scene.path.length > 1) {
      ctx.strokeStyle = '#5c7d95';
      ctx.lineWidth = 1.5;
      ctx.setLineDash([6, 4]);
      ctx.beginPath();
      scene.path.forEach((p, i) => {
        const [sx, sy] = view.at(p.x, p.y);
        if (i === 0) ctx.moveTo(sx, sy);
        else ctx.lineTo(sx, sy);
      });
      ctx.stroke();
      ctx.setLineDash([]);
    }
    ctx.strokeStyle = '#c9d6df';
    ctx.lineWidth = 3;
    for (const wall of scene.walls) {
      ctx.beginPath();
      ctx.moveTo(...view.at(wall.x0, wall.y0));
      ctx.lineTo(...view.at(wall.x1, wall.y1));
      ctx.stroke();
    }
    ctx.fillStyle = '#3d5567';
    ctx.strokeStyle = '#8aa1b1';
    ctx.lineWidth = 1;
    for (const o of scene.obstacles) {
      ctx.beginPath();
      ctx.arc(...view.at(o.x, o.y), Math.max(o.r * view.scale, 1), 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
    }
  }

  // Each drone's last TRAIL_S seconds, fading with age.
  function drawTrails(ctx, view) {
    const now = state.frame ? state.frame.t : 0;
    ctx.lineWidth = 1.5;
    for (const [id, trail] of state.trails) {
      ctx.strokeStyle = modeColour(id);
      for (let i = 1; i < trail.length; i++) {
        ctx.globalAlpha = Math.max(0.05, 1 - (now - trail[i].t) / TRAIL_S) * 0.7;
        ctx.beginPath();
        ctx.moveTo(...view.at(trail[i - 1].x, trail[i - 1].y));
        ctx.lineTo(...view.at(trail[i].x, trail[i].y));
        ctx.stroke();
      }
    }
    ctx.globalAlpha = 1;
  }

  // The colour of drone `id`'s current mode.
  function modeColour(id) {
    const d = state.frame && state.frame.drones.find((e) => e.id === id);
    return d ? MODE_COLOURS[d.mode] || UNKNOWN_MODE_COLOUR : '#6c757d';
  }

  // Pairs closer than PAIR_RANGE * d_in, labelled with their distance [m];
  // red below d_in.
  function drawPairs(ctx, view, pairs, byId) {
    const dIn = state.scene ? state.scene.d_in : null;
    ctx.font = '11px sans-serif';
    ctx.lineWidth = 1;
    for (const p of pairs) {
      const a = byId.get(p.a);
      const b = byId.get(p.b);
      if (!a || !b || (dIn !== null && p.d >= PAIR_RANGE * dIn)) continue;
      const colour = dIn !== null && p.d < dIn ? '#ff4d4d' : '#8fb8d6';
      const [ax, ay] = view.at(a.x, a.y);
      const [bx, by] = view.at(b.x, b.y);
      ctx.strokeStyle = colour;
      ctx.fillStyle = colour;
      ctx.beginPath();
      ctx.moveTo(ax, ay);
      ctx.lineTo(bx, by);
      ctx.stroke();
      ctx.fillText(p.d.toFixed(2), (ax + bx) / 2 + 3, (ay + by) / 2 - 3);
    }
  }

  // The desired slot: a hollow circle and a line from the drone to it.
  function drawSlot(ctx, view, d) {
    if (!d.slot) return;
    const [dx, dy] = view.at(d.x, d.y);
    const [sx, sy] = view.at(d.slot.x, d.slot.y);
    ctx.strokeStyle = MODE_COLOURS[d.mode] || UNKNOWN_MODE_COLOUR;
    ctx.globalAlpha = 0.6;
    ctx.lineWidth = 1;
    ctx.setLineDash([3, 3]);
    ctx.beginPath();
    ctx.moveTo(dx, dy);
    ctx.lineTo(sx, sy);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.beginPath();
    ctx.arc(sx, sy, 6, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.globalAlpha = 1;
  }

  // A triangle pointing along psi (clockwise from north: screen direction
  // (sin psi, -cos psi)), coloured by mode, with the drone's id.
  function drawDrone(ctx, view, d) {
    const [x, y] = view.at(d.x, d.y);
    const fx = Math.sin(d.psi);  // forward, screen px per px
    const fy = -Math.cos(d.psi);
    const len = 11;  // nose to centre [px]
    const half = 6;  // half width at the tail [px]
    ctx.fillStyle = MODE_COLOURS[d.mode] || UNKNOWN_MODE_COLOUR;
    ctx.strokeStyle = d.leading ? '#ffffff' : '#0b2233';
    ctx.lineWidth = d.leading ? 2 : 1;
    ctx.beginPath();
    ctx.moveTo(x + fx * len, y + fy * len);
    ctx.lineTo(x - fx * len * 0.6 - fy * half, y - fy * len * 0.6 + fx * half);
    ctx.lineTo(x - fx * len * 0.6 + fy * half, y - fy * len * 0.6 - fx * half);
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
    ctx.fillStyle = '#e8f1f7';
    ctx.font = 'bold 12px sans-serif';
    ctx.fillText(String(d.id), x + 10, y - 10);
  }

  // The longest 1, 2 or 5 x 10^k metres not longer than `metres`.
  function niceLength(metres) {
    const p = 10 ** Math.floor(Math.log10(metres));
    for (const m of [5, 2, 1]) if (m * p <= metres) return m * p;
    return p;
  }

  // A scale bar of about 120 px at the bottom left, and a north arrow.
  function drawScaleBar(ctx, view, h) {
    const metres = niceLength(120 / view.scale);
    const px = metres * view.scale;
    const x0 = 16;
    const y0 = h - 18;
    ctx.strokeStyle = '#e8f1f7';
    ctx.fillStyle = '#e8f1f7';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x0, y0 - 5);
    ctx.lineTo(x0, y0);
    ctx.lineTo(x0 + px, y0);
    ctx.lineTo(x0 + px, y0 - 5);
    ctx.stroke();
    ctx.font = '12px sans-serif';
    ctx.fillText(`${metres >= 1 ? metres : metres.toPrecision(1)} m`, x0 + px + 6, y0);
    ctx.fillText('N ↑', x0, 24);
  }

  // ----------------------------------------------------------------- panel

  function setText(id, text) {
    const el = $(id);
    if (el.textContent !== text) el.textContent = text;
  }
  const orDash = (v, digits) => (v === null || v === undefined ? '–' :
                                 digits === undefined ? String(v) : v.toFixed(digits));

  // Each drone's latest state as <div class="drone" data-id data-x data-y data-mode ...>.
  function renderDroneState(frame) {
    const nodes = frame.drones.map((d) => {
      const el = document.createElement('div');
      el.className = 'drone';
      Object.assign(el.dataset, {id: d.id, x: d.x, y: d.y, psi: d.psi, mode: d.mode,
                                 leading: d.leading, u: d.u === null ? '' : d.u});
      return el;
    });
    $('drones').replaceChildren(...nodes);
  }

  function renderPanel() {
    const s = state.scene;
    const f = state.frame;
    setText('scenario', s && s.scenario ? s.scenario : '–');
    setText('run', orDash(f && f.run_id !== null ? f.run_id : s ? s.run_id : null));
    setText('state', f && f.state ? f.state : '–');
    const steps = f && f.steps !== null ? f.steps : s ? s.steps : null;
    setText('step', orDash(f ? f.step : null));
    setText('steps', orDash(steps));
    setText('time', orDash(f ? f.t : null, 1));
    const done = f && steps ? Math.min(100, (100 * f.step) / steps) : 0;  // [%]
    $('progress-bar').style.width = `${done}%`;
    if (!f) return;
    renderDroneTable(f.drones);
    setText('misses', orDash(f.misses));
    setText('lost', orDash(f.lost));
    $('lost').classList.toggle('alarm', f.lost > 0);
    renderMinPair(f.min_pair, s ? s.d_in : null);
  }

  function renderDroneTable(drones) {
    const rows = drones.map((d) => {
      const tr = document.createElement('tr');
      const cells = [String(d.id), d.mode, d.leading ? 'yes' : '', orDash(d.u, 2)];
      for (const text of cells) tr.appendChild(document.createElement('td')).textContent = text;
      tr.children[1].style.color = MODE_COLOURS[d.mode] || UNKNOWN_MODE_COLOUR;
      return tr;
    });
    $('drone-table').tBodies[0].replaceChildren(...rows);
  }

  function renderMinPair(pair, dIn) {
    const el = $('min-pair');
    const limit = dIn === null ? '' : ` (d_in ${dIn} m)`;
    el.textContent = pair ? `${pair.d.toFixed(2)} m, ${pair.a}–${pair.b}${limit}` : `–${limit}`;
    el.classList.toggle('alarm', pair !== null && dIn !== null && pair.d < dIn);
  }

  // The last MAX_EVENTS events, newest first; foxglove.Log levels 3
  // (warning) and up are highlighted.
  function renderEvents() {
    const items = state.events.map((e) => {
      const li = document.createElement('li');
      li.className = e.level >= 4 ? 'error' : e.level === 3 ? 'warning' : '';
      li.textContent = `${e.t === null ? '' : `${e.t.toFixed(1)} s  `}${e.message}`;
      return li;
    });
    $('events').replaceChildren(...items);
  }

  // ------------------------------------------------------------------ start

  window.addEventListener('resize', scheduleDraw);
  bindReplayControls();
  scheduleDraw();
  connect();
})();
