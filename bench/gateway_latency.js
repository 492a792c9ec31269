// End-to-end latency from a server's sample (its wall_time_ns stamp) to a WebSocket client's
// receipt through parasim-gateway, for N real-time ARD sessions at 50 Hz, with the gateway's CPU
// and memory over the window. Same host, so both ends read the same wall clock.
//   PARASIM_SERVER=... PARASIM_GATEWAY=... PARASIM_CTL=... \
//     NODE_PATH=client_examples/openmct/node_modules node bench/gateway_latency.js [SESSIONS] [SECONDS]
'use strict';
const fs = require('node:fs');
const { execFileSync } = require('node:child_process');
const h = require('../tests/client/gateway_support.js');

const sessions = Number(process.argv[2] || 1);
const seconds = Number(process.argv[3] || 10);

function cpuTicks(pid) {
  const f = fs.readFileSync(`/proc/${pid}/stat`, 'utf8').split(') ')[1].split(' ');
  return Number(f[11]) + Number(f[12]); // utime + stime
}

(async () => {
  await h.startServer('');
  const gw = await h.startGateway([]);
  const ctl = (...a) => execFileSync(process.env.PARASIM_CTL, ['--loopback', '--domain', String(h.domain), ...a]);
  for (let i = 1; i <= sessions; ++i) {
    ctl('create', '--mission', 'ard', '--id', `b${i}`, '--clock', 'realtime', '--rate', '50');
    ctl('start', `b${i}`);
  }
  const ws = await h.connect(gw.port);
  const lat = [];
  let counting = false;
  ws.on('message', (m) => {
    if (!counting) return;
    const now = Date.now();
    const j = JSON.parse(m.toString());
    for (const s of j.states || []) lat.push(now - s.utc);
  });
  await h.request(ws, { op: 'subscribe', key: 'parasim/local/*/state', points: ['altitude_m', 'airspeed_m_s'], rate_hz: 50 });
  await new Promise((r) => setTimeout(r, 1000));
  const c0 = cpuTicks(gw.pid);
  const t0 = Date.now();
  counting = true;
  await new Promise((r) => setTimeout(r, seconds * 1000));
  counting = false;
  const cpu = (cpuTicks(gw.pid) - c0) / 100 / ((Date.now() - t0) / 1000);
  lat.sort((a, b) => a - b);
  const q = (p) => lat[Math.min(lat.length - 1, Math.floor(p * lat.length))];
  console.log(JSON.stringify({ sessions, seconds, samples: lat.length,
    rate_per_session_hz: lat.length / seconds / sessions, latency_ms: { p50: q(0.5), p99: q(0.99), max: lat[lat.length - 1] },
    gateway_cpu_fraction_of_one_core: Number(cpu.toFixed(3)), gateway_rss_mib: Number((h.rssBytes(gw.pid) / 1048576).toFixed(1)) }));
  ws.close();
  await h.stopAll();
})().catch(async (e) => { console.error(e); await h.stopAll(); process.exit(1); });
