// SPDX-License-Identifier: Apache-2.0
// node page_replay.mjs URL --drones N --screenshot FILE [--timeout-s S]
// The built-in page of a real `shoal-view --replay run.mcap`, in Debian's
// chromium: the page says replay and shows its controls, one marker per
// drone that moves; the pause button stops the run's clock (the server's
// /api/replay says so and the page's step stays put), a speed of 4 and play
// start it again at that speed. Leaves a screenshot. Every wait takes its
// share of --timeout-s. Prints a JSON line last; exits 1 naming what failed.
import {openPage, waitFor, drones, viewState, screenshot, checkPng, deadline} from './browser.mjs';

const args = process.argv.slice(2);
const url = args[0];
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const n = Number(opt('--drones'));
const shot = opt('--screenshot');
const budget = deadline(Number(opt('--timeout-s', '90')) * 1000);
const left = () => budget.remaining();
if (!url || !(n > 0) || !shot) {
  console.error('usage: node page_replay.mjs URL --drones N --screenshot FILE [--timeout-s S]');
  process.exit(2);
}
const replayState = async () => (await fetch(new URL('api/replay', url))).json();
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const playText = (p) => p.$eval('#play', (el) => el.textContent);

let browser;
try {
  const opened = await openPage(url, {timeoutMs: left()});
  browser = opened.browser;
  const page = opened.page;
  const first = await waitFor(page, async (p) => {
    const s = await viewState(p);
    return s.conn === 'replay' && s.replay && s.drones.length === n && s;
  }, left(), `#conn replay, the controls and ${n} drones`);
  await waitFor(page, async (p) => {
    const now = await drones(p);
    return now.some((d, i) => d.x !== first.drones[i].x || d.y !== first.drones[i].y);
  }, left(), 'the drones to move');

  // Pause: the server stops the run's clock, and the page's step with it.
  if ((await playText(page)) !== 'pause') throw new Error('a playing replay shows no pause button');
  await page.click('#play');
  await waitFor(page, async (p) => (await playText(p)) === 'play', left(), 'the button to say play');
  const paused = await waitFor(page, async () => {
    const r = await replayState();
    return r.playing === false && r;
  }, left(), 'GET /api/replay to say paused');
  // Frames sent before the pause may still arrive: wait until the step holds.
  let held = null;
  await waitFor(page, async (p) => {
    const a = (await viewState(p)).step;
    await sleep(500);
    const b = (await viewState(p)).step;
    held = a === b ? b : null;
    return held !== null;
  }, left(), 'the step to hold while paused');
  await sleep(1000);
  const still = (await viewState(page)).step;
  if (still !== held) throw new Error(`paused, yet the step went from ${held} to ${still}`);
  const stillServer = await replayState();
  if (stillServer.t !== paused.t) {
    throw new Error(`paused, yet the server's clock went from ${paused.t} to ${stillServer.t}`);
  }

  // Speed 4, play: the clock runs again, at that speed.
  await page.select('#speed', '4');
  await page.click('#play');
  const playing = await waitFor(page, async () => {
    const r = await replayState();
    return r.playing === true && r.speed === 4 && r;
  }, left(), 'GET /api/replay to say playing at speed 4');
  await waitFor(page, async (p) => (await viewState(p)).step > held, left(),
                'the step to advance again');
  const png = await screenshot(page, shot);
  checkPng(png);
  const end = await viewState(page);
  console.log(JSON.stringify({drones: end.drones.length, paused_step: held, paused_t: paused.t,
                              step: end.step, speed: playing.speed, end_t: playing.end,
                              screenshot_bytes: png.length}));
  await browser.close();
  process.exit(0);
} catch (err) {
  console.error(`page_replay: ${err.message}`);
  if (browser) await browser.close();
  process.exit(1);
}
