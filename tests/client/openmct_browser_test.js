// The Open MCT app end to end in Debian's headless Chromium, driven by puppeteer-core: a real
// parasim-server (recording), a real parasim-gateway serving the app, an ARD session that has
// flown a while before the gateway starts (so that its beginning is only in the recording).
// Checks: the app loads; the object tree shows the live session; the descent layout's plots
// receive realtime values; a plot opened late gets the earlier flight from history (the
// recording); a session created while the page is open appears in the tree. Screenshots go to
// $PARASIM_SCREENSHOT_DIR. Exit 77 (skipped) only without Chromium; the npm packages are
// installed from the lockfile (npm ci) when they are missing. Every wait is bounded.
'use strict';
const fs = require('node:fs');
const path = require('node:path');
const { execFileSync } = require('node:child_process');

const appDir = path.resolve(__dirname, '../../client_examples/openmct');
const chromium = process.env.PARASIM_CHROMIUM || '/usr/bin/chromium';
if (!fs.existsSync(chromium)) {
  console.log(`SKIP: no Chromium at ${chromium}: apt-get install chromium (scripts/setup-debian.sh)`);
  process.exit(77);
}
if (!fs.existsSync(path.join(appDir, 'node_modules/puppeteer-core')) ||
    !fs.existsSync(path.join(appDir, 'node_modules/openmct/dist/openmct.js'))) {
  console.log('# npm ci in client_examples/openmct (from package-lock.json)');
  execFileSync('npm', ['ci', '--no-audit', '--no-fund'], { cwd: appDir, stdio: 'inherit', timeout: 600000,
    env: { ...process.env, PUPPETEER_SKIP_DOWNLOAD: '1' } });
}
module.paths.unshift(path.join(appDir, 'node_modules'));
const test = require('node:test');
const assert = require('node:assert/strict');
const os = require('node:os');
const puppeteer = require('puppeteer-core');
const h = require('./gateway_support.js');

const shots = process.env.PARASIM_SCREENSHOT_DIR || fs.mkdtempSync(path.join(os.tmpdir(), 'parasim-shots-'));
fs.mkdirSync(shots, { recursive: true });
const dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'parasim-openmct-test-'));
let gw, browser, page, s1Start;

function ctl(...args) {
  return execFileSync(process.env.PARASIM_CTL, ['--loopback', '--domain', String(h.domain), '--json', ...args],
                      { timeout: 20000 }).toString();
}

async function until(fn, timeoutMs, what) {
  const t0 = Date.now();
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() - t0 > timeoutMs) throw new Error(`timed out after ${timeoutMs} ms: ${what}`);
    await new Promise((r) => setTimeout(r, 200));
  }
}

const stats = () => page.evaluate(() => window.parasim && JSON.parse(JSON.stringify(window.parasim.gateway.stats)));

// The tree item whose name starts with `name`, expanding it if `expand`.
async function treeItem(name, expand) {
  return page.evaluate((n, e) => {
    const items = [...document.querySelectorAll('.c-tree__item')];
    const item = items.find((i) => (i.querySelector('.c-tree__item__name')?.textContent || '').trim().startsWith(n));
    if (!item) return false;
    if (e) {
      const t = item.querySelector('.c-disclosure-triangle');
      if (t && !t.classList.contains('c-disclosure-triangle--expanded')) t.click();
    }
    return true;
  }, name, expand);
}

test.before(async () => {
  await h.startServer(dataDir);
  ctl('create', '--mission', 'ard', '--id', 's1', '--clock', 'realtime', '--time-scale', '10');
  ctl('start', 's1');
  s1Start = Date.now();
  await new Promise((r) => setTimeout(r, 4000)); // 40 s of flight that only the recording holds
  gw = await h.startGateway(['--www', appDir, '--data-dir', dataDir]);
  browser = await puppeteer.launch({ executablePath: chromium, headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--window-size=1600,1000'] });
  page = await browser.newPage();
  await page.setViewport({ width: 1600, height: 1000 });
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(e.message));
});

test.after(async () => {
  if (browser) await browser.close();
  await h.stopAll();
  fs.rmSync(dataDir, { recursive: true, force: true });
  console.log(`# screenshots in ${shots}`);
});

test('the app loads from the gateway and the tree shows the live session', async () => {
  await page.goto(`http://127.0.0.1:${gw.port}/`, { waitUntil: 'load', timeout: 30000 });
  await until(() => treeItem('parasim', true), 15000, 'the parasim root in the tree');
  await until(() => treeItem('server local', true), 15000, 'server local in the tree');
  await until(() => treeItem('s1 (ARD, RUNNING)', false), 15000, 'session s1 in the tree');
  await page.screenshot({ path: path.join(shots, '1-tree.png') });
  assert.deepEqual(page.errors, []);
});

test('the descent layout: plots receive realtime values, status and events show', async () => {
  await page.goto(`http://127.0.0.1:${gw.port}/#/browse/parasim:root/parasim:srv~local/parasim:ses~local~s1/parasim:lay~local~s1`,
                  { waitUntil: 'load', timeout: 30000 });
  const first = await until(async () => {
    const s = await stats();
    return s && s.points.altitude_m && s.points.altitude_m.n >= 3 && s.points.altitude_m;
  }, 20000, 'realtime altitude samples in the plot');
  await new Promise((r) => setTimeout(r, 2000));
  const later = (await stats()).points.altitude_m;
  assert.ok(later.n > first.n + 5, `more samples came: ${first.n} then ${later.n}`);
  assert.ok(later.last < first.last, `the capsule descends: ${first.last} m then ${later.last} m`);
  assert.ok(later.utc > Date.now() - 5000, 'and they are live');
  for (const p of ['airspeed_m_s', 'load_factor_g', 'drogue.riser_force_N', 'drogue.status']) {
    assert.ok((await stats()).points[p]?.n > 0, `realtime values of ${p}`);
  }
  // The plots drew them: each plot of the layout has a canvas, the status a named value, the
  // event list rows (bounded waits: a loaded machine renders late).
  let lastView = null;
  const view = await until(async () => {
    const v = lastView = await page.evaluate(() => ({
      plots: document.querySelectorAll('.c-object-view canvas').length,
      text: document.querySelector('.l-shell__main-container')?.innerText || ''
    }));
    return v.plots >= 4 && /drogue status\s+(STOWED|INFLATING|OPEN|RELEASED)/.test(v.text) &&
      /TIMELINE_EVENT|PEAK_LOAD|PARACHUTE_[A-Z_]+/.test(v.text) && v;
  }, 30000, 'four plots, the parachute status by name and the event list').catch((e) => {
    throw new Error(`${e.message}: ${lastView && lastView.plots} canvases, text ${JSON.stringify(lastView && lastView.text).slice(0, 1500)}`);
  });
  assert.ok(view.plots >= 4);
  await page.screenshot({ path: path.join(shots, '2-descent-layout.png') });
});

test('a plot opened late shows the earlier flight, from the recording', async () => {
  // A fresh page (its own connection and counters), as a display opened now.
  const late = await browser.newPage();
  await late.setViewport({ width: 1600, height: 1000 });
  await late.goto(`http://127.0.0.1:${gw.port}/#/browse/parasim:root/parasim:srv~local/parasim:ses~local~s1/parasim:plot~local~s1~altitude`,
                  { waitUntil: 'load', timeout: 30000 });
  const reply = await until(async () => {
    const s = await late.evaluate(() => window.parasim && JSON.parse(JSON.stringify(window.parasim.gateway.stats)));
    return s && s.historyReplies.find((r) => r.columns && r.columns.includes('altitude_m') && r.rows > 10);
  }, 20000, 'a history reply for the altitude');
  assert.ok(reply.from_recording > 0, `rows from the recording: ${JSON.stringify(reply)}`);
  // It starts at the session's start, before the gateway existed (within the estimate's slack).
  assert.ok(Math.abs(reply.first_utc - s1Start) < 3000, `first row ${reply.first_utc - s1Start} ms from the start`);
  // The plot's y axis reaches the altitude of mortar fire (13994 m): the whole flight is drawn.
  const ticks = await until(async () => {
    const t = await late.evaluate(() => [...document.querySelectorAll('.gl-plot-tick, .gl-plot-y-tick-label, .gl-plot-tick-label')]
      .map((e) => Number(e.textContent.replace(/[^0-9.-]/g, ''))).filter((v) => Number.isFinite(v)));
    return t.some((v) => v >= 12000) && t;
  }, 10000, 'a y tick at 12000 m or more');
  assert.ok(ticks.length > 0);
  await late.screenshot({ path: path.join(shots, '3-late-plot.png') });
  await late.close();
});

test('a new session appears in the tree', async () => {
  await page.goto(`http://127.0.0.1:${gw.port}/#/browse/parasim:root/parasim:srv~local`, { waitUntil: 'load', timeout: 30000 });
  await until(() => treeItem('parasim', true), 15000, 'the root');
  await until(() => treeItem('server local', true), 15000, 'the server');
  await until(() => treeItem('s1 (', false), 15000, 's1');
  assert.equal(await treeItem('s2 (', false), false);
  ctl('create', '--mission', 'ard', '--id', 's2', '--clock', 'lockstep');
  await until(() => treeItem('s2 (ARD, CREATED)', false), 30000, 's2 in the tree');
  await page.screenshot({ path: path.join(shots, '4-new-session.png') });
  ctl('delete', 's2');
  await until(async () => !(await treeItem('s2 (', false)), 30000, 's2 gone from the tree');
});
