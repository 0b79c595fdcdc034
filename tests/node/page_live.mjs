// SPDX-License-Identifier: Apache-2.0
// node page_live.mjs URL --drones N --lost ID --screenshot FILE [--timeout-s S]
// The built-in page of a real shoal-view during a real run, in Debian's
// chromium: waits for one marker per drone, checks they move between two
// reads, then prints "kill ID" on stdout and waits (the test kills that
// drone) until the page shows it as lost; leaves a screenshot. Every wait
// takes its share of --timeout-s. Prints a JSON line last; exits 1 naming
// what failed.
import {openPage, waitFor, drones, viewState, screenshot, checkPng, deadline} from './browser.mjs';

const args = process.argv.slice(2);
const url = args[0];
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const n = Number(opt('--drones'));
const lost = Number(opt('--lost', '-1'));
const shot = opt('--screenshot');
const budget = deadline(Number(opt('--timeout-s', '90')) * 1000);
const left = () => budget.remaining();
if (!url || !(n > 0) || !shot) {
  console.error('usage: node page_live.mjs URL --drones N [--lost ID] --screenshot FILE');
  process.exit(2);
}

let browser;
try {
  const opened = await openPage(url, {timeoutMs: left()});
  browser = opened.browser;
  const page = opened.page;
  await waitFor(page, async (p) => (await drones(p)).length === n, left(), `${n} drones`);
  const first = await drones(page);
  // Moving: some drone's drawn position changes while the run goes on.
  const moved = await waitFor(page, async (p) => {
    const now = await drones(p);
    return now.some((d, i) => d.x !== first[i].x || d.y !== first[i].y) && now;
  }, left(), 'the drones to move');
  const state = await viewState(page);
  if (state.conn !== 'live') throw new Error(`connection shows '${state.conn}', not live`);
  let lostMode = null;
  if (lost >= 0) {
    console.log(`kill ${lost}`);
    await waitFor(page, async (p) => (await drones(p)).find((d) => d.id === lost)?.mode === 'lost',
                  left(), `drone ${lost} shown as lost`);
    lostMode = 'lost';
  }
  const png = await screenshot(page, shot);
  checkPng(png);
  const end = await viewState(page);
  console.log(JSON.stringify({drones: moved.length, step: end.step, lost: lostMode,
                              events: end.events.slice(0, 5), screenshot_bytes: png.length}));
  await browser.close();
  process.exit(0);
} catch (err) {
  console.error(`page_live: ${err.message}`);
  if (browser) await browser.close();
  process.exit(1);
}
