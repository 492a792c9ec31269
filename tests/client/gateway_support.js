// Shared by the gateway's node tests: start the real parasim-server and parasim-gateway on
// loopback with a domain of their own, talk to the gateway with the `ws` package, stop them.
// Every wait is bounded.
'use strict';
const { spawn } = require('node:child_process');
const fs = require('node:fs');
const path = require('node:path');

function requireWs() {
  try {
    return require('ws');
  } catch (e) {
    console.log('SKIP: the ws package is not installed: run `npm ci` in client_examples/openmct ' +
                '(scripts/setup-debian.sh does)');
    process.exit(77);
  }
}
const WebSocket = requireWs();

const domain = Number(process.env.PARASIM_TEST_DOMAIN || (1 + (process.pid % 200)));
const children = [];

function start(exe, args, name) {
  const child = spawn(exe, args, { stdio: ['pipe', 'pipe', 'pipe'] });
  child.name = name;
  child.out = '';
  child.stdout.on('data', (d) => { child.out += d.toString(); });
  child.stderr.on('data', (d) => { child.out += d.toString(); });
  children.push(child);
  return child;
}

function waitFor(predicate, timeoutMs, what) {
  return new Promise((resolve, reject) => {
    const t0 = Date.now();
    const poll = () => {
      let v;
      try { v = predicate(); } catch (e) { v = undefined; }
      if (v) return resolve(v);
      if (Date.now() - t0 > timeoutMs) return reject(new Error(`timed out after ${timeoutMs} ms: ${what}`));
      setTimeout(poll, 20);
    };
    poll();
  });
}

async function startServer(dataDir) {
  const args = ['--loopback', '-d', String(domain), '--log-level', 'warn'];
  args.push('--data-dir', dataDir || '');
  const s = start(process.env.PARASIM_SERVER, args, 'parasim-server');
  await new Promise((r) => setTimeout(r, 300));
  return s;
}

async function startGateway(extra = []) {
  const g = start(process.env.PARASIM_GATEWAY,
                  ['--loopback', '--domain', String(domain), '--port', '0', ...extra], 'parasim-gateway');
  const m = await waitFor(() => /listening on http:\/\/127\.0\.0\.1:(\d+)\//.exec(g.out), 10000,
                          'the gateway says where it listens:\n' + g.out);
  g.port = Number(m[1]);
  return g;
}

// A client that keeps every message and waits for the ones it wants.
function connect(port, options = {}) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`, options);
    ws.messages = [];
    ws.waiters = [];
    ws.on('message', (m) => {
      let j;
      try { j = JSON.parse(m.toString()); } catch (e) { j = { unparsable: m.toString() }; }
      ws.messages.push(j);
      ws.waiters = ws.waiters.filter((w) => !w(j));
    });
    ws.on('open', () => resolve(ws));
    ws.on('error', reject);
    ws.closed = new Promise((r) => ws.on('close', (code, reason) => r({ code, reason: reason.toString() })));
  });
}

// The first message (already received or to come) that satisfies `pred`.
function next(ws, pred, timeoutMs = 5000, what = 'a message') {
  const seen = ws.messages.find(pred);
  if (seen) return Promise.resolve(seen);
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`timed out after ${timeoutMs} ms waiting for ${what}; ` +
                                                    `got ${JSON.stringify(ws.messages.slice(-3)).slice(0, 800)}`)),
                             timeoutMs);
    ws.waiters.push((j) => {
      if (!pred(j)) return false;
      clearTimeout(timer);
      resolve(j);
      return true;
    });
  });
}

let nextId = 0;
async function request(ws, body, timeoutMs = 5000) {
  const id = `r${++nextId}`;
  ws.send(JSON.stringify({ ...body, id }));
  return next(ws, (j) => j.id === id, timeoutMs, `the reply to ${body.op}`);
}

function rssBytes(pid) {
  const status = fs.readFileSync(`/proc/${pid}/status`, 'utf8');
  const m = /VmRSS:\s+(\d+) kB/.exec(status);
  return m ? Number(m[1]) * 1024 : 0;
}

async function httpJson(port, p) {
  const res = await fetch(`http://127.0.0.1:${port}${p}`);
  return { status: res.status, body: await res.json() };
}

async function stopAll() {
  for (const c of children) {
    if (c.exitCode !== null) continue;
    c.kill('SIGTERM');
  }
  const t0 = Date.now();
  while (children.some((c) => c.exitCode === null && c.signalCode === null) && Date.now() - t0 < 10000) {
    await new Promise((r) => setTimeout(r, 50));
  }
  for (const c of children) {
    if (c.exitCode === null && c.signalCode === null) c.kill('SIGKILL');
  }
}

module.exports = { WebSocket, domain, start, startServer, startGateway, connect, next, request,
                   rssBytes, httpJson, stopAll, waitFor, children, path };
