// SPDX-License-Identifier: Apache-2.0
// A headless browser for the tests of shoal-view's page: Debian's chromium
// driven through puppeteer-core, and the page's state read from its DOM
// (#conn, #step, #bad, #events, #drones > .drone[data-*], see
// agents/view/web/view.js).
//
// Every wait takes its time-out from the caller (a test derives them from its
// own budget, see deadline()); nothing here assumes how fast the machine is.
//
//   const {browser, page} = await openPage('http://127.0.0.1:8765/', {timeoutMs});
//   await waitFor(page, async (p) => (await drones(p)).length === 4, timeoutMs, '4 drones');
//   await screenshot(page, 'view.png');
//   await browser.close();
import {access, constants, writeFile} from 'node:fs/promises';
import {inflateSync} from 'node:zlib';
import puppeteer from 'puppeteer-core';

export const CHROMIUM = process.env.SHOAL_CHROMIUM || '/usr/bin/chromium';
// --no-sandbox: the tests run as root in containers, where chromium's sandbox
// cannot start. chromium prints harmless dbus and /dev/shm complaints.
const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu'];
const POLL_MS = 100;  // DOM polling period of waitFor()

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

function needTimeout(timeoutMs, what) {
  if (!(Number.isFinite(timeoutMs) && timeoutMs > 0)) {
    throw new Error(`${what}: timeoutMs must be a positive number of milliseconds, ` +
                    `not ${timeoutMs}`);
  }
}

// A budget of `totalMs` for a whole test: remaining() is what is left of it
// (never below 1 ms, so that a late wait still fails with its own message).
export function deadline(totalMs) {
  needTimeout(totalMs, 'deadline');
  const end = Date.now() + totalMs;
  return {remaining: () => Math.max(1, end - Date.now())};
}

// Waits until `file` exists and is executable (chromium may still be being
// installed), then resolves with it; throws naming it after timeoutMs.
export async function waitForExecutable(file, timeoutMs) {
  needTimeout(timeoutMs, 'waitForExecutable');
  const end = Date.now() + timeoutMs;
  for (;;) {
    try {
      await access(file, constants.X_OK);
      return file;
    } catch (err) {
      if (Date.now() >= end) {
        throw new Error(`${file}: not executable after ${timeoutMs} ms: ${err.message}`);
      }
      await sleep(500);
    }
  }
}

// Starts chromium headless; every protocol call and the start-up itself are
// bounded by timeoutMs.
export async function launchBrowser({timeoutMs, executablePath = CHROMIUM} = {}) {
  needTimeout(timeoutMs, 'launchBrowser');
  const started = Date.now();
  await waitForExecutable(executablePath, timeoutMs);
  return puppeteer.launch({
    executablePath,
    headless: true,
    args: CHROMIUM_ARGS,
    timeout: Math.max(1, timeoutMs - (Date.now() - started)),
    protocolTimeout: timeoutMs,
  });
}

// What a page logged: its console messages, its uncaught errors, the URLs it
// requested and the requests that failed.
const logs = new WeakMap();
export function pageLog(page) {
  return logs.get(page);
}

// Opens `url` in a new page (of `browser`, or of a chromium started for it)
// and waits for its load event. Resolves with {browser, page}; the caller
// closes the browser.
export async function openPage(url, {timeoutMs, browser, width = 1280, height = 800} = {}) {
  needTimeout(timeoutMs, 'openPage');
  const started = Date.now();
  const own = !browser;
  const b = browser || (await launchBrowser({timeoutMs}));
  try {
    const page = await b.newPage();
    const log = {console: [], errors: [], requests: [], failed: []};
    logs.set(page, log);
    page.on('console', (m) => log.console.push(`${m.type()}: ${m.text()}`));
    page.on('pageerror', (err) => log.errors.push(String(err)));
    page.on('request', (r) => log.requests.push(r.url()));
    page.on('requestfailed', (r) => log.failed.push(`${r.url()}: ${r.failure()?.errorText}`));
    const left = Math.max(1, timeoutMs - (Date.now() - started));
    page.setDefaultTimeout(left);
    await page.setViewport({width, height});
    await page.goto(url, {waitUntil: 'load', timeout: left});
    return {browser: b, page};
  } catch (err) {
    if (own) await b.close();
    throw err;
  }
}

// Polls `predicate(page)` (a node-side function, may be async) every POLL_MS
// until it returns a truthy value, and resolves with that value. After
// timeoutMs it throws naming `what` and the last value `describe(page)`
// returned (the page's state by default).
export async function waitFor(page, predicate, timeoutMs, what = 'the condition',
                              describe = viewState) {
  needTimeout(timeoutMs, `waitFor(${what})`);
  const end = Date.now() + timeoutMs;
  for (;;) {
    const value = await predicate(page);
    if (value) return value;
    if (Date.now() >= end) {
      let state;
      try {
        state = JSON.stringify(await describe(page));
      } catch (err) {
        state = `(cannot read the page: ${err.message})`;
      }
      throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}; the page: ${state}`);
    }
    await sleep(Math.min(POLL_MS, Math.max(1, end - Date.now())));
  }
}

// Every drone as the page last drew it: [{id, x [m north], y [m east],
// psi [rad], mode, leading, u [m/s] or null}], by id.
export async function drones(page) {
  return page.$$eval('#drones > .drone', (els) => els.map((el) => ({
    id: Number(el.dataset.id),
    x: Number(el.dataset.x),
    y: Number(el.dataset.y),
    psi: Number(el.dataset.psi),
    mode: el.dataset.mode,
    leading: el.dataset.leading === 'true',
    u: el.dataset.u === '' ? null : Number(el.dataset.u),
  })).sort((a, b) => a.id - b.id));
}

// The page's state in one read: connection, latest step (null before the
// first frame), bad-frame count, events (newest first), whether the replay
// controls show, and the drones.
export async function viewState(page) {
  const dom = await page.evaluate(() => {
    const text = (id) => document.getElementById(id).textContent;
    return {
      conn: text('conn'),
      step: text('step'),
      bad: text('bad'),
      scenario: text('scenario'),
      state: text('state'),
      events: [...document.querySelectorAll('#events li')].map((li) => li.textContent),
      replay: !document.getElementById('replay').hidden,
    };
  });
  const step = Number(dom.step);
  const bad = /bad frames: (\d+)/.exec(dom.bad);
  return {
    ...dom,
    step: dom.step.trim() === '' || !Number.isFinite(step) ? null : step,
    bad: bad ? Number(bad[1]) : null,
    drones: await drones(page),
  };
}

// Distinct colours of the canvas `selector` and how many pixels have each of
// `colours` ([[r, g, b], ...], exactly): {distinct, counts: [n, ...]}.
export async function canvasColours(page, colours = [], selector = '#map') {
  return page.$eval(selector, (canvas, wanted) => {
    const {data} = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    const seen = new Set();
    const counts = wanted.map(() => 0);
    for (let i = 0; i < data.length; i += 4) {
      seen.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
      wanted.forEach(([r, g, b], k) => {
        if (data[i] === r && data[i + 1] === g && data[i + 2] === b) counts[k] += 1;
      });
    }
    return {distinct: seen.size, counts};
  }, colours);
}

// Writes a PNG of the whole viewport to `file` and resolves with its bytes.
export async function screenshot(page, file) {
  const png = Buffer.from(await page.screenshot({type: 'png'}));
  await writeFile(file, png);
  return png;
}

// Checks that `png` is a picture rather than a blank: at least `minBytes`
// long and its pixel rows (the inflated IDAT data) made of more than a
// handful of byte values. Throws saying which.
export function checkPng(png, {minBytes = 10 * 1024} = {}) {
  const signature = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  if (png.length < 8 || !png.subarray(0, 8).equals(signature)) throw new Error('not a PNG');
  if (png.length < minBytes) {
    throw new Error(`PNG of ${png.length} bytes, expected at least ${minBytes}`);
  }
  const idat = [];
  for (let at = 8; at + 8 <= png.length;) {  // chunks: u32 BE length, type, data, crc
    const length = png.readUInt32BE(at);
    if (png.toString('latin1', at + 4, at + 8) === 'IDAT') {
      idat.push(png.subarray(at + 8, at + 8 + length));
    }
    at += 12 + length;
  }
  const rows = inflateSync(Buffer.concat(idat));
  const values = new Set(rows);
  if (values.size <= 16) {
    throw new Error(`PNG pixels take only ${values.size} byte values: a blank picture`);
  }
  return {bytes: png.length, byteValues: values.size};
}
