// SPDX-License-Identifier: Apache-2.0
// The built-in page of shoal-view (agents/view/web) in a real browser against
// a fake viewer speaking the reference Foxglove WebSocket server
// (fake_view_server.mjs): it connects and subscribes, draws the 4 drones and
// follows them, shows a drone lost, skips and counts malformed frames without
// breaking, keeps the last 50 events, reconnects after the server went away,
// and drives the replay controls. Writes a screenshot of the map.
//
//   node page_fake_server.mjs [--screenshot FILE] [--timeout-ms N]
//
// FILE also from SHOAL_VIEW_SCREENSHOT (default: page_fake_server.png in the
// temporary folder); N, the budget of the whole test, from
// SHOAL_NODE_TEST_TIMEOUT_MS (default 100000). SHOAL_VIEW_WEB_DIR overrides
// the page's folder.
import assert from 'node:assert/strict';
import os from 'node:os';
import path from 'node:path';
import {fileURLToPath} from 'node:url';
import {parseArgs} from 'node:util';
import {checkPng, canvasColours, deadline, drones, openPage, pageLog, screenshot, viewState,
        waitFor} from './browser.mjs';
import {startFakeView} from './fake_view_server.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const {values: args} = parseArgs({options: {
  'screenshot': {type: 'string'},
  'timeout-ms': {type: 'string'},
}});
const screenshotFile =
    args.screenshot || process.env.SHOAL_VIEW_SCREENSHOT ||
    path.join(os.tmpdir(), 'page_fake_server.png');
const totalMs = Number(args['timeout-ms'] || process.env.SHOAL_NODE_TEST_TIMEOUT_MS || 100000);
const webDir = process.env.SHOAL_VIEW_WEB_DIR || path.join(here, '../../agents/view/web');
const MODE_RGB = {lost: [0xd6, 0x28, 0x28], leading: [0xe9, 0xa2, 0x3b], armed: [0x2a, 0x9d, 0x8f]};

const budget = deadline(totalMs);
const ok = (what) => console.log(`ok: ${what}`);

// Waits for viewState(page) to satisfy `check` (what, state) and returns that state.
async function waitState(page, what, check) {
  let last;
  await waitFor(page, async (p) => check((last = await viewState(p))), budget.remaining(), what);
  ok(what);
  return last;
}

async function connects(page) {
  const s = await waitState(page, '#conn live with 4 drones',
                            (v) => v.conn === 'live' && v.drones.length === 4);
  assert.deepEqual(s.drones.map((d) => d.id), [1, 2, 3, 4]);
  assert.equal(s.replay, false, 'replay controls hidden when /api/replay answers 404');
  assert.equal(s.bad, 0, 'no bad frames in a clean run');
  await waitState(page, 'the scene shown (scenario name)',
                  (v) => v.scenario === 'synthetic-circles');
}

async function follows(page) {
  const first = await viewState(page);
  await waitState(page, 'every drone moved and #step increased', (v) =>
    v.step > first.step && v.drones.length === 4 &&
    v.drones.every((d, i) => d.x !== first.drones[i].x || d.y !== first.drones[i].y));
  const d = first.drones;
  assert.equal(d[0].mode, 'leading');
  assert.equal(d[0].leading, true);
  assert.equal(d[2].mode, 'armed', 'drone 3 armed before it is lost');
  for (const e of d) {
    assert.ok([e.x, e.y, e.psi].every(Number.isFinite), `drone ${e.id} pose: ${JSON.stringify(e)}`);
  }
}

async function losesDrone3(page, server) {
  server.lose(3);
  const s = await waitState(page, 'drone 3 lost', (v) => v.drones[2]?.mode === 'lost');
  assert.deepEqual(s.drones.filter((d) => d.mode === 'lost').map((d) => d.id), [3]);
  await waitState(page, 'the event "drone 3 lost" listed',
                  (v) => v.events.some((e) => e.endsWith('drone 3 lost')));
  await waitFor(page, (p) => p.$eval('#lost', (el) => el.textContent === '1'), budget.remaining(),
                '#lost showing 1');
}

// Malformed payloads on the frame channel: each skipped and counted, and
// the frames after them drawn as before.
async function skipsBadFrames(page, server) {
  const bad = [
    Buffer.from('{"t": 1.0, "step": '),  // not JSON
    Buffer.from(JSON.stringify({t: 1.0})),  // no step, no drones
    Buffer.from([0xff, 0xfe, 0x7b, 0x7d]),  // not UTF-8
    Buffer.from(JSON.stringify({  // a drone's x not a number
      t: 1, step: 1, drones: [{id: 1, x: 'north', y: 0, psi: 0, mode: 'armed'}]})),
    Buffer.from('[]'),  // not an object
  ];
  const before = await viewState(page);
  for (const bytes of bad) server.publishRaw(server.channels.frame, bytes);
  const s = await waitState(page, `${bad.length} malformed frames counted`,
                            (v) => v.bad === before.bad + bad.length);
  await waitState(page, 'frames drawn again after the malformed ones',
                  (v) => v.step > s.step && v.drones.length === 4 && v.bad === s.bad);
  const title = await page.$eval('#bad', (el) => el.title);
  assert.match(title, /\/shoal\/view\/frame: /, 'the last reason names the channel');
}

async function keeps50Events(page, server) {
  for (let i = 1; i <= 60; i++) server.event(`checkpoint ${i}`, 2);
  const s = await waitState(page, 'the last 50 events kept, newest first',
                            (v) => v.events.length === 50 && v.events[0].endsWith('checkpoint 60'));
  assert.ok(s.events[49].endsWith('checkpoint 11'), `oldest kept: ${s.events[49]}`);
}

// The map drawn: the lost drone in its colour, the leader in its own, and a
// picture rather than a blank.
async function drawsMap(page) {
  const {distinct, counts} = await waitFor(page, async (p) => {
    const c = await canvasColours(p, [MODE_RGB.lost, MODE_RGB.leading, MODE_RGB.armed]);
    return c.counts.every((n) => n > 0) ? c : null;
  }, budget.remaining(), 'the lost, leading and armed colours on the canvas',
  (p) => canvasColours(p, [MODE_RGB.lost, MODE_RGB.leading, MODE_RGB.armed]));
  assert.ok(distinct > 8, `the canvas has ${distinct} colours`);
  ok(`canvas: ${distinct} colours, lost/leading/armed pixels ${counts.join('/')}`);
  const png = await screenshot(page, screenshotFile);
  const check = checkPng(png);
  ok(`screenshot ${screenshotFile}: ${check.bytes} bytes, ${check.byteValues} byte values`);
}

// The server goes away and comes back as a replayer: the page says
// disconnected, connects again by itself, shows the replay controls and
// drives them.
async function reconnectsToReplay(page, server) {
  server.setReplay({playing: false, speed: 1, t: 12.5, end: 220});
  server.refuse(true);
  await waitState(page, '#conn disconnected while the server refuses',
                  (v) => v.conn === 'disconnected');
  server.refuse(false);
  const s = await waitState(page, '#conn replay after reconnecting, controls shown',
                            (v) => v.conn === 'replay' && v.replay);
  await waitState(page, 'frames again after reconnecting',
                  (v) => v.step > s.step && v.drones.length === 4);
  await page.click('#play');
  await waitFor(page, (p) => p.$eval('#play', (el) => el.textContent === 'pause'),
                budget.remaining(), 'the play button turned into pause');
  await page.select('#speed', '4');
  await waitFor(page, () => server.replayRequests.includes('?play=1&speed=4'), budget.remaining(),
                'GET /api/replay?play=1&speed=4');
  assert.deepEqual(server.replayRequests, ['?play=1&speed=1', '?play=1&speed=4']);
  ok(`replay requests: ${server.replayRequests.join(' ')}`);
}

// Nothing fetched but from the server's origin, nothing failed, no uncaught error.
function checkLog(page, origin) {
  const log = pageLog(page);
  const foreign = log.requests.filter((u) => !u.startsWith(origin) && !u.startsWith('data:'));
  assert.deepEqual(foreign, [], 'requests to other origins');
  assert.deepEqual(log.failed, [], 'failed requests');
  assert.deepEqual(log.errors, [], 'uncaught errors in the page');
  ok(`${log.requests.length} requests, all to ${origin}; no page errors`);
}

async function main() {
  const server = await startFakeView({webDir});
  let browser;
  const watchdog = setTimeout(() => {
    console.error(`page_fake_server: over its budget of ${totalMs} ms`);
    process.exit(1);
  }, totalMs + 5000);
  watchdog.unref();
  try {
    const opened = await openPage(server.url, {timeoutMs: budget.remaining()});
    browser = opened.browser;
    const {page} = opened;
    await connects(page);
    await follows(page);
    await losesDrone3(page, server);
    await skipsBadFrames(page, server);
    await keeps50Events(page, server);
    await drawsMap(page);
    await reconnectsToReplay(page, server);
    checkLog(page, new URL(server.url).origin);
    const d = await drones(page);
    assert.equal(d.length, 4);
  } finally {
    if (browser) await browser.close();
    await server.close();
    clearTimeout(watchdog);
  }
  console.log('page_fake_server: all checks passed');
}

main().catch((err) => {
  console.error(`page_fake_server: FAILED: ${err.stack || err}`);
  process.exitCode = 1;
});
