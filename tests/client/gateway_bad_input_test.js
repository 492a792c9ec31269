// parasim-gateway under bad input, with the real parasim-server and parasim-gateway processes
// on loopback (a DDS domain of their own) and WebSocket clients of the `ws` package: malformed
// and huge messages, unknown points and sessions, a client that never reads, 100 connections at
// once and one more than allowed, commands off and on. After each, the gateway still serves.
// Every loop and wait is bounded. Run by ctest (tests/client/CMakeLists.txt):
//   node tests/client/gateway_bad_input_test.js   (PARASIM_SERVER, PARASIM_GATEWAY set)
'use strict';
const test = require('node:test');
const assert = require('node:assert/strict');
const os = require('node:os');
const fs = require('node:fs');
const path = require('node:path');
const h = require('./gateway_support.js');

let gw;        // commands off, at most 101 connections
let gwCmd;     // --allow-commands
const dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'parasim-gw-test-'));

test.before(async () => {
  await h.startServer(dataDir);
  gwCmd = await h.startGateway(['--allow-commands', '--data-dir', dataDir]);
  gw = await h.startGateway(['--max-connections', '101', '--max-queue-bytes', String(4 << 20),
                             '--idle-timeout', '8', '--data-dir', dataDir]);
  // A real-time ARD session, created through the gateway's command path.
  const ws = await h.connect(gwCmd.port);
  const created = await h.request(ws, { op: 'command', command: { kind: 'CREATE', session_id: 'g1',
    mission_name: 'ard', clock_mode: 'realtime', time_scale: 1 } }, 15000);
  assert.equal(created.reply.code, 'OK', JSON.stringify(created));
  const started = await h.request(ws, { op: 'command', command: { kind: 'START', session_id: 'g1' } });
  assert.equal(started.reply.code, 'OK', JSON.stringify(started));
  ws.close();
});

test.after(async () => {
  await h.stopAll();
  fs.rmSync(dataDir, { recursive: true, force: true });
});

async function stillServes(port) {
  const ws = await h.connect(port);
  const pong = await h.request(ws, { op: 'ping' });
  assert.equal(pong.op, 'pong');
  const sub = await h.request(ws, { op: 'subscribe', key: 'parasim/*/g1/state', points: ['altitude_m'], rate_hz: 20 });
  assert.equal(sub.op, 'subscribed');
  const data = await h.next(ws, (j) => j.op === 'data' && j.states, 5000, 'a state sample');
  assert.ok(data.states[0].values.altitude_m > 0);
  ws.close();
}

test('malformed JSON, wrong shapes and unknown ops get a clear error; the connection stays', async () => {
  const ws = await h.connect(gw.port);
  const cases = [
    ['{not json', 'INVALID_ARGUMENT', /malformed JSON/],
    ['[1,2,3]', 'INVALID_ARGUMENT', /JSON object/],
    ['42', 'INVALID_ARGUMENT', /JSON object/],
    ['{"id":"x"}', 'INVALID_ARGUMENT', /no "op"/],
    ['{"op":"fly","id":"x"}', 'INVALID_ARGUMENT', /unknown op 'fly'/],
    ['{"op":"subscribe","id":"x"}', 'INVALID_ARGUMENT', /needs "key"/],
    ['{"op":"subscribe","id":"x","key":"parasim//s1"}', 'INVALID_ARGUMENT', /level 2 is empty/],
    ['{"op":"subscribe","id":"x","key":"parasim/**","rate_hz":"fast"}', 'INVALID_ARGUMENT', /rate_hz/],
    ['{"op":"subscribe","id":"x","key":"parasim/**","rate_hz":1e9}', 'INVALID_ARGUMENT', /outside/],
    ['{"op":"subscribe","id":"x","key":"parasim/**","points":"altitude_m"}', 'INVALID_ARGUMENT', /array/],
    ['{"op":"history","id":"x","session":"../etc"}', 'INVALID_ARGUMENT', /identifiers/],
    ['{"op":"history","id":"x","session":"g1","start":"yesterday"}', 'INVALID_ARGUMENT', /bad field/],
    ['{"op":"unsubscribe","id":"x","sub":999}', 'NOT_FOUND', /subscriptions/],
  ];
  for (const [text, code, message] of cases) {
    const before = ws.messages.length;
    ws.send(text);
    const reply = await h.next(ws, (j) => ws.messages.indexOf(j) >= before && j.op === 'error', 3000, text);
    assert.equal(reply.code, code, text);
    assert.match(reply.message, message, text);
  }
  const pong = await h.request(ws, { op: 'ping' });
  assert.equal(pong.op, 'pong');
  ws.close();
  await stillServes(gw.port);
});

test('unknown points and sessions are NOT_FOUND naming them', async () => {
  const ws = await h.connect(gw.port);
  let r = await h.request(ws, { op: 'subscribe', key: 'parasim/**', points: ['altitude_m', 'warp_factor'] });
  assert.equal(r.code, 'NOT_FOUND');
  assert.match(r.message, /unknown point "warp_factor"/);
  r = await h.request(ws, { op: 'subscribe', key: 'parasim/**', points: [42] });
  assert.equal(r.code, 'NOT_FOUND');
  r = await h.request(ws, { op: 'history', session: 'nosuch', points: ['altitude_m'] });
  assert.equal(r.code, 'NOT_FOUND');
  assert.match(r.message, /no session 'nosuch'/);
  r = await h.request(ws, { op: 'history', session: 'g1', points: ['drogue.lift_N'] });
  assert.equal(r.code, 'NOT_FOUND');
  // A key expression that matches nothing is a valid subscription that sends nothing.
  r = await h.request(ws, { op: 'subscribe', key: 'parasim/elsewhere/*/state', rate_hz: 50 });
  assert.equal(r.op, 'subscribed');
  await new Promise((res) => setTimeout(res, 300));
  assert.ok(!ws.messages.some((j) => j.op === 'data' && j.sub === r.sub));
  ws.close();
  await stillServes(gw.port);
});

test('huge messages: an error reply, read and dropped; beyond 16 MiB the connection is closed', async () => {
  const ws = await h.connect(gw.port);
  for (const size of [200 * 1024, 3 * 1024 * 1024]) {
    const before = ws.messages.length;
    ws.send(JSON.stringify({ op: 'ping', pad: 'x'.repeat(size) }));
    const err = await h.next(ws, (j) => ws.messages.indexOf(j) >= before && j.op === 'error', 10000, 'the size error');
    assert.equal(err.code, 'INVALID_ARGUMENT');
    assert.match(err.message, /larger than the gateway's limit of 65536 bytes/);
    assert.equal((await h.request(ws, { op: 'ping' })).op, 'pong');  // still open
  }
  const rss = h.rssBytes(gw.pid);
  ws.send('y'.repeat(20 * 1024 * 1024));
  const closed = await Promise.race([ws.closed, new Promise((r) => setTimeout(() => r(null), 10000))]);
  assert.ok(closed, 'closed within 10 s');
  // 1009 (too big) when the close frame arrives before the connection is torn down, else 1006.
  assert.ok([1009, 1006].includes(closed.code), `close code ${closed.code}`);
  assert.ok(h.rssBytes(gw.pid) - rss < 40 * 1048576, 'the 20 MiB message was not all held');
  await stillServes(gw.port);
});

test('binary frames are refused with an error', async () => {
  const ws = await h.connect(gw.port);
  ws.send(Buffer.from([1, 2, 3, 4]));
  const err = await h.next(ws, (j) => j.op === 'error', 3000, 'the binary error');
  assert.match(err.message, /binary message refused/);
  ws.close();
});

test('a client that never reads: memory stays bounded, others are served, it is closed', async () => {
  const rss0 = h.rssBytes(gw.pid);
  const slow = await h.connect(gw.port);
  // Everything at the highest rate, then never read again.
  slow.send(JSON.stringify({ op: 'subscribe', id: 's', key: 'parasim/**', rate_hz: 100 }));
  await h.next(slow, (j) => j.op === 'data', 5000, 'first data');
  slow._socket.pause();
  const watcher = await h.connect(gw.port);
  await h.request(watcher, { op: 'subscribe', key: 'parasim/*/g1/state', points: ['altitude_m'], rate_hz: 10 });
  // The slow client asks for the dictionary over and over (about 30 kB each): the replies
  // pile up in the gateway (past the kernel's buffers) until its queue limit (4 MiB here)
  // closes the connection.
  let peak = rss0;
  const deferred0 = (await h.httpJson(gw.port, '/api/stats')).body.data_deferred;
  for (let i = 0; i < 2000; ++i) {
    slow.send(JSON.stringify({ op: 'dictionary', id: `d${i}` }));
    if (i % 200 === 0) {
      await new Promise((r) => setTimeout(r, 50));
      peak = Math.max(peak, h.rssBytes(gw.pid));
    }
  }
  const t0 = Date.now();
  let closedSlow = 0;
  while (Date.now() - t0 < 10000) {
    closedSlow = (await h.httpJson(gw.port, '/api/stats')).body.closed_slow;
    peak = Math.max(peak, h.rssBytes(gw.pid));
    if (closedSlow >= 1) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  assert.ok(closedSlow >= 1, 'the gateway closed the client that does not read');
  assert.ok((await h.httpJson(gw.port, '/api/stats')).body.data_deferred > deferred0,
            'its samples waited instead of queueing');
  // The watcher got samples at its rate all along (about 10 Hz: at least 5 in the time).
  const before = watcher.messages.filter((j) => j.op === 'data').length;
  await new Promise((r) => setTimeout(r, 1000));
  const after = watcher.messages.filter((j) => j.op === 'data').length;
  assert.ok(after - before >= 5, `watcher received ${after - before} messages in 1 s`);
  const growth = peak - rss0;
  console.log(`# gateway RSS ${(rss0 / 1048576).toFixed(1)} MiB before, peak ${(peak / 1048576).toFixed(1)} MiB`);
  assert.ok(growth < 64 * 1048576, `RSS grew by ${growth} bytes`);
  watcher.close();
  slow.terminate();
});

test('a client that stops reading samples only is not closed: it gets fewer, newer samples', async () => {
  const slow = await h.connect(gw.port);
  await h.request(slow, { op: 'subscribe', key: 'parasim/**', rate_hz: 100 });
  slow._socket.pause();
  const s0 = (await h.httpJson(gw.port, '/api/stats')).body;
  await new Promise((r) => setTimeout(r, 3000));
  const s1 = (await h.httpJson(gw.port, '/api/stats')).body;
  assert.equal(s1.closed_slow, s0.closed_slow, 'not closed: samples do not queue');
  assert.ok(s1.rss_bytes - s0.rss_bytes < 32 * 1048576);
  slow._socket.resume();
  const fresh = await h.next(slow, (j) => j.op === 'data' && j.states &&
                             j.states[0].utc > Date.now() - 1000, 5000, 'a fresh sample after resuming');
  assert.ok(fresh);
  slow.close();
});

test('100 connections at once are all served; the 101st over the limit is refused clearly', async () => {
  // The connections of the tests before are gone (bounded wait).
  for (let t0 = Date.now(); Date.now() - t0 < 15000;) {
    if ((await h.httpJson(gw.port, '/api/stats')).body.ws_open === 0) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  const conns = await Promise.all(Array.from({ length: 100 }, () => h.connect(gw.port)));
  for (const c of conns) {
    c.send(JSON.stringify({ op: 'subscribe', id: 'a', key: 'parasim/*/g1/state', points: ['altitude_m', 'airspeed_m_s'], rate_hz: 10 }));
  }
  await Promise.all(conns.map((c) => h.next(c, (j) => j.op === 'data' && j.states, 10000, 'data on every connection')));
  const stats = (await h.httpJson(gw.port, '/api/stats')).body;
  assert.ok(stats.ws_open >= 100, JSON.stringify(stats));
  // One more is allowed (101), the next is refused with 503 and a JSON reason.
  const extra = await h.connect(gw.port);
  const refused = await new Promise((resolve) => {
    const ws = new h.WebSocket(`ws://127.0.0.1:${gw.port}/ws`);
    ws.on('unexpected-response', (req, res) => {
      let body = '';
      res.on('data', (d) => { body += d; });
      res.on('end', () => resolve({ status: res.statusCode, body }));
    });
    ws.on('open', () => resolve({ status: 101 }));
    ws.on('error', () => {});
  });
  assert.equal(refused.status, 503);
  assert.match(refused.body, /RESOURCE_EXHAUSTED/);
  extra.close();
  for (const c of conns) c.close();
  const t0 = Date.now();
  while (Date.now() - t0 < 10000) {
    if ((await h.httpJson(gw.port, '/api/stats')).body.ws_open === 0) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  assert.equal((await h.httpJson(gw.port, '/api/stats')).body.ws_open, 0);
  await stillServes(gw.port);
});

test('HTTP: bad paths are 404, no file outside the www folder', async () => {
  for (const p of ['/nope', '/../etc/passwd', '/%2e%2e/etc/passwd', '/ws']) {
    const res = await fetch(`http://127.0.0.1:${gw.port}${p}`);
    assert.equal(res.status, 404, p);
    await res.text();
  }
  const d = await h.httpJson(gw.port, '/dictionary.json');
  assert.equal(d.status, 200);
  assert.equal(d.body.format, 'parasim-dictionary');
});

test('commands: off by default, with --allow-commands validated and answered as parasim-ctl', async () => {
  let ws = await h.connect(gw.port);
  let r = await h.request(ws, { op: 'command', command: { kind: 'PAUSE', session_id: 'g1' } });
  assert.equal(r.code, 'PERMISSION_DENIED');
  assert.match(r.message, /--allow-commands/);
  ws.close();
  ws = await h.connect(gwCmd.port);
  r = await h.request(ws, { op: 'command', command: { kind: 'WARP', session_id: 'g1' } });
  assert.equal(r.code, 'INVALID_ARGUMENT');
  r = await h.request(ws, { op: 'command', command: { kind: 'PAUSE', session_id: 'nosuch' } });
  assert.equal(r.reply.code, 'NOT_FOUND');           // the server's answer
  r = await h.request(ws, { op: 'command', command: { kind: '_SET', session_id: 'g1' } });
  assert.equal(r.code, 'INVALID_ARGUMENT');
  r = await h.request(ws, { op: 'command', command: { kind: 'SET', session_id: 'g1', set_key: 'time_scale', set_value: '-3' } });
  assert.equal(r.reply.code, 'INVALID_ARGUMENT');    // refused by the client library before sending
  assert.equal(r.reply.client_error, true);
  r = await h.request(ws, { op: 'command', command: { kind: 'SET', session_id: 'g1', set_key: 'time_scale', set_value: '500' } });
  assert.equal(r.reply.code, 'INVALID_ARGUMENT');    // refused by the server (its limit 100)
  assert.notEqual(r.reply.client_error, true);
  r = await h.request(ws, { op: 'command', command: { kind: 'GET', session_id: 'g1' } });
  assert.equal(r.reply.code, 'OK');
  assert.ok(r.reply.state.altitude_m > 0);
  ws.close();
});
