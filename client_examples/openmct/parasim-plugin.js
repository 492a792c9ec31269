// The parasim plugin for Open MCT (docs/openmct.md): an object tree of parasim servers, their
// sessions and each session's points, discovered live from parasim-gateway; realtime and
// historical telemetry providers; a ready descent layout and a ground-track view per session.
//
// One WebSocket to the gateway (docs/gateway.md). Every Open MCT subscription is one gateway
// subscription (a key expression, the point, a rate); history requests ask the gateway, which
// answers from the session's recording and its own recent memory. Plain script (no bundler): it
// defines window.ParasimPlugin.
(function () {
  'use strict';
  const NS = 'parasim';
  const SEP = '~';

  // ---------------------------------------------------------------------------------------------
  // The gateway connection: requests by id, subscriptions by number, reconnection.
  class Gateway {
    constructor(url) {
      this.url = url;
      this.nextId = 1;
      this.pending = new Map(); // id -> {resolve, reject}
      this.subs = new Map(); // local handle -> {body, onData, sub}
      this.bySub = new Map(); // gateway sub number -> handle
      this.queue = [];
      this.connected = false;
      this.stats = { messages: 0, data: 0, errors: [], historyReplies: [], reconnects: 0, points: {} };
      this.connect();
    }

    connect() {
      this.ws = new WebSocket(this.url);
      this.ws.onopen = () => {
        this.connected = true;
        this.queue.splice(0).forEach((m) => this.ws.send(m));
        // Subscriptions survive a reconnection (the gateway forgot them).
        for (const [handle, s] of this.subs) this.sendSubscribe(handle, s);
      };
      this.ws.onmessage = (event) => this.onMessage(JSON.parse(event.data));
      this.ws.onclose = () => {
        this.connected = false;
        this.bySub.clear();
        this.stats.reconnects++;
        setTimeout(() => this.connect(), 1000);
      };
    }

    send(obj) {
      const text = JSON.stringify(obj);
      if (this.connected) this.ws.send(text);
      else this.queue.push(text);
    }

    // History requests wait their turn: the gateway answers a few per connection at a time.
    request(body) {
      if (body.op !== 'history') return this.requestNow(body);
      return new Promise((resolve, reject) => {
        this.historyQueue = this.historyQueue || [];
        this.historyQueue.push({ body, resolve, reject });
        this.pumpHistory();
      });
    }

    pumpHistory() {
      this.historyActive = this.historyActive || 0;
      while (this.historyActive < 2 && this.historyQueue.length) {
        const { body, resolve, reject } = this.historyQueue.shift();
        this.historyActive++;
        this.requestNow(body).then(resolve, reject).finally(() => {
          this.historyActive--;
          this.pumpHistory();
        });
      }
    }

    requestNow(body) {
      const id = `q${this.nextId++}`;
      return new Promise((resolve, reject) => {
        this.pending.set(id, { resolve, reject });
        this.send({ ...body, id });
      });
    }

    subscribe(body, onData) {
      const handle = `s${this.nextId++}`;
      const s = { body, onData, sub: null };
      this.subs.set(handle, s);
      this.sendSubscribe(handle, s);
      return () => {
        this.subs.delete(handle);
        if (s.sub !== null) {
          this.bySub.delete(s.sub);
          this.send({ op: 'unsubscribe', sub: s.sub });
        }
      };
    }

    sendSubscribe(handle, s) {
      s.sub = null;
      this.send({ ...s.body, op: 'subscribe', id: handle });
    }

    onMessage(m) {
      this.stats.messages++;
      if (m.op === 'data') {
        this.stats.data++;
        const handle = this.bySub.get(m.sub);
        const s = handle && this.subs.get(handle);
        if (s) s.onData(m);
        return;
      }
      if (m.op === 'subscribed') {
        const s = this.subs.get(m.id);
        if (s) {
          s.sub = m.sub;
          this.bySub.set(m.sub, m.id);
        } else {
          this.send({ op: 'unsubscribe', sub: m.sub }); // unsubscribed before the reply
        }
        return;
      }
      if (m.op === 'error') this.stats.errors.push(m);
      if (m.op === 'history') {
        this.stats.historyReplies.push({ session: m.session, stream: m.stream, columns: m.columns,
          rows: m.rows ? m.rows.length : (m.events || []).length,
          first_utc: m.rows && m.rows.length ? m.rows[0][0] : null,
          from_recording: m.from_recording, from_memory: m.from_memory });
      }
      const p = m.id && this.pending.get(m.id);
      if (p) {
        this.pending.delete(m.id);
        if (m.op === 'error') p.reject(new Error(`${m.code}: ${m.message}`));
        else p.resolve(m);
      }
    }
  }

  // ---------------------------------------------------------------------------------------------
  // Identifiers: parasim:srv~<server>, ses~<server>~<session>, pt~<server>~<session>~<point>,
  // ev~..., lay~..., plot~<server>~<session>~<name>, trk~..., tbl~...

  const id = (...parts) => ({ namespace: NS, key: parts.join(SEP) });
  const keyOf = (identifier) => identifier.key.split(SEP);

  function valueMetadata(point, enumerations) {
    const v = { key: 'value', name: point.name, hints: { range: 1 }, source: 'value' };
    if (point.unit) v.unit = point.unit;
    if (point.type === 'enum') {
      v.format = 'enum';
      v.enumerations = (enumerations[point.enumeration] || []).map((e) => ({ value: e.value, string: e.name }));
    } else if (point.type === 'string') {
      v.format = 'string';
    } else {
      v.format = 'float';
    }
    if (point.range) {
      if (point.range.min !== null) v.min = point.range.min;
      if (point.range.max !== null) v.max = point.range.max;
    }
    return v;
  }

  const UTC = { key: 'utc', source: 'utc', name: 'Time', format: 'utc', hints: { domain: 1 } };

  function ParasimPlugin(options = {}) {
    return function install(openmct) {
      const gateway = new Gateway(options.url || `ws://${window.location.host}/ws`);
      const rateHz = options.rateHz || 10;
      const store = new Map(); // key string -> domain object (created and updated here)
      const sessions = new Map(); // "server~session" -> SessionInfo JSON
      const servers = new Map(); // server id -> ServerInfo JSON
      let dictionary = null;
      const dictionaryReady = gateway.request({ op: 'dictionary' }).then((m) => {
        dictionary = m.dictionary;
        dictionary.byKey = new Map(dictionary.points.map((p) => [p.key, p]));
        return dictionary;
      });
      window.parasim = { gateway, store, sessions, servers }; // for the browser test and debugging

      // Servers and sessions are folders (Open MCT's folder views list what they hold).
      openmct.types.addType('parasim.telemetry', { name: 'parasim point', cssClass: 'icon-telemetry' });
      openmct.types.addType('parasim.events', { name: 'parasim events', cssClass: 'icon-telemetry' });
      openmct.types.addType('parasim.groundtrack', { name: 'Ground track', cssClass: 'icon-image' });

      const ROOT = id('root');
      store.set('root', { identifier: ROOT, name: 'parasim', type: 'folder', location: 'ROOT', composition: [] });
      openmct.objects.addRoot(ROOT);

      // The points a session has: the state points, its mission's parachutes only.
      function sessionPoints(info) {
        const mission = dictionary.missions.find((m) => m.name === info.mission_name);
        const chutes = mission ? mission.parachutes : [];
        return dictionary.points.filter((p) => p.stream === 'state' &&
          !['run', 'seq', 'wall_time_ns'].includes(p.key) && (!p.parachute || chutes.includes(p.parachute)));
      }

      function buildSession(info) {
        const s = info.server, n = info.session;
        const sesKey = ['ses', s, n].join(SEP);
        const loc = `${NS}:${sesKey}`;
        const points = sessionPoints(info);
        const children = [];
        for (const p of points) {
          const o = { identifier: id('pt', s, n, p.key), name: `${n} ${p.name}`, type: 'parasim.telemetry',
            location: loc, telemetry: { values: [UTC, valueMetadata(p, dictionary.enumerations)] },
            parasim: { server: s, session: n, point: p.key } };
          store.set(o.identifier.key, o);
        }
        const ev = { identifier: id('ev', s, n), name: `${n} events`, type: 'parasim.events', location: loc,
          parasim: { server: s, session: n },
          telemetry: { values: [UTC,
            { key: 'event', name: 'Event', format: 'string', hints: { range: 1 } },
            { key: 'kind', name: 'Kind', format: 'enum', hints: { range: 2 },
              enumerations: (dictionary.enumerations.EventKind || []).map((e) => ({ value: e.name, string: e.name })) },
            { key: 'parachute_name', name: 'Parachute', format: 'string', hints: { range: 3 } },
            { key: 'sim_time_s', name: 'Sim time', unit: 's', format: 'float', hints: { range: 4 } },
            { key: 'altitude_m', name: 'Altitude', unit: 'm', format: 'float', hints: { range: 5 } },
            { key: 'load_factor_g', name: 'Load factor', unit: 'g', format: 'float', hints: { range: 6 } },
            { key: 'riser_force_N', name: 'Riser force', unit: 'N', format: 'float', hints: { range: 7 } },
            { key: 'message', name: 'Message', format: 'string', hints: { range: 8 } }] } };
        store.set(ev.identifier.key, ev);
        const has = (k) => points.some((p) => p.key === k);
        const pt = (k) => id('pt', s, n, k);
        const plot = (name, title, keys) => {
          const comp = keys.filter(has).map(pt);
          const o = { identifier: id('plot', s, n, name), name: `${n} ${title}`, type: 'telemetry.plot.overlay',
            location: loc, composition: comp, configuration: { series: [] } };
          store.set(o.identifier.key, o);
          return o.identifier;
        };
        const chutes = (dictionary.missions.find((m) => m.name === info.mission_name) || { parachutes: [] }).parachutes;
        const altitude = plot('altitude', 'altitude', ['altitude_m']);
        const airspeed = plot('airspeed', 'airspeed', ['airspeed_m_s']);
        const load = plot('load', 'load factor', ['load_factor_g']);
        const forces = plot('forces', 'riser and canopy forces',
          chutes.flatMap((c) => [`${c}.riser_force_N`, `${c}.drag_N`]));
        const table = { identifier: id('tbl', s, n), name: `${n} event list`, type: 'table', location: loc,
          composition: [ev.identifier], configuration: { hiddenColumns: {}, columnWidths: {} } };
        store.set(table.identifier.key, table);
        const track = { identifier: id('trk', s, n), name: `${n} ground track`, type: 'parasim.groundtrack',
          location: loc, parasim: { server: s, session: n } };
        store.set(track.identifier.key, track);
        const items = [];
        const sub = (ident, x, y, w, h) => items.push({ type: 'subobject-view', id: `${ident.key}-item`, identifier: ident,
          x, y, width: w, height: h, hasFrame: true, fontSize: 'default', font: 'default' });
        // Grid units of 10 px: 110 wide fits a 1600 px window with the tree and the inspector.
        sub(altitude, 0, 0, 55, 27);
        sub(airspeed, 55, 0, 55, 27);
        sub(load, 0, 27, 55, 25);
        sub(forces, 55, 27, 55, 25);
        chutes.forEach((c, i) => {
          if (!has(`${c}.status`)) return;
          items.push({ type: 'telemetry-view', id: `${c}-status-item`, identifier: pt(`${c}.status`),
            x: i * 30, y: 53, width: 29, height: 4, displayMode: 'all', value: 'value',
            stroke: '', fill: '', color: '', fontSize: 'default', font: 'default' });
        });
        sub(track.identifier, 0, 58, 40, 32);
        sub(table.identifier, 40, 58, 70, 32);
        const layout = { identifier: id('lay', s, n), name: `${n} descent`, type: 'layout', location: loc,
          composition: [altitude, airspeed, load, forces, table.identifier, track.identifier,
            ...chutes.filter((c) => has(`${c}.status`)).map((c) => pt(`${c}.status`))],
          configuration: { layoutGrid: [10, 10], items, objectStyles: {}, toolbarStyle: {} } };
        store.set(layout.identifier.key, layout);
        children.push(layout.identifier, track.identifier, table.identifier, ev.identifier,
          altitude, airspeed, load, forces, ...points.map((p) => pt(p.key)));
        const session = { identifier: id('ses', s, n), name: `${n} (${info.mission_name}, ${info.status})`,
          type: 'folder', location: `${NS}:${['srv', s].join(SEP)}`, composition: children,
          parasim: { server: s, session: n } };
        store.set(sesKey, session);
      }

      // The catalog, live: servers and sessions appear and disappear.
      async function setComposition(key, composition) {
        const o = store.get(key);
        const old = JSON.stringify(o.composition);
        if (old === JSON.stringify(composition)) return;
        const obj = await openmct.objects.get(o.identifier);
        openmct.objects.mutate(obj, 'composition', composition);
        o.composition = composition;
      }

      async function onCatalog(m) {
        await dictionaryReady;
        if (m.servers) {
          for (const srv of m.servers) servers.set(srv.server, srv);
        }
        if (m.sessions) {
          sessions.clear();
          for (const info of m.sessions) {
            sessions.set(`${info.server}${SEP}${info.session}`, info);
            if (!servers.has(info.server)) servers.set(info.server, { server: info.server });
          }
        }
        for (const [srv] of servers) {
          const key = ['srv', srv].join(SEP);
          if (!store.has(key)) {
            store.set(key, { identifier: id('srv', srv), name: `server ${srv}`, type: 'folder',
              location: `${NS}:root`, composition: [] });
          }
        }
        const bySrv = new Map([...servers.keys()].map((s) => [s, []]));
        for (const info of sessions.values()) {
          const sesKey = ['ses', info.server, info.session].join(SEP);
          const known = store.get(sesKey);
          if (!known || !known.name.endsWith(`, ${info.status})`)) {
            buildSession(info);
            if (known) {
              const obj = await openmct.objects.get(known.identifier);
              openmct.objects.mutate(obj, 'name', store.get(sesKey).name);
            }
          }
          bySrv.get(info.server).push(id('ses', info.server, info.session));
        }
        await setComposition('root', [...servers.keys()].sort().map((s) => id('srv', s)));
        for (const [srv, list] of bySrv) await setComposition(['srv', srv].join(SEP), list);
      }
      gateway.subscribe({ key: 'parasim/*/*/info', rate_hz: 2 }, onCatalog);
      gateway.subscribe({ key: 'parasim/*/server', rate_hz: 1 }, onCatalog);

      openmct.objects.addProvider(NS, {
        // A page opened on a session's object asks for it before the catalog has come: wait
        // for it a little (the catalog arrives within a second of connecting).
        async get(identifier) {
          await dictionaryReady;
          for (let waited = 0; !store.has(identifier.key) && waited < 5000; waited += 50) {
            await new Promise((r) => setTimeout(r, 50));
          }
          const o = store.get(identifier.key);
          if (o) return JSON.parse(JSON.stringify(o));
          return { identifier, name: `missing: ${identifier.key}`, type: 'unknown' };
        },
        // Views (plots, layouts) save their settings: kept for this page's life.
        create(o) { store.set(o.identifier.key, JSON.parse(JSON.stringify(o))); return Promise.resolve(true); },
        update(o) { store.set(o.identifier.key, JSON.parse(JSON.stringify(o))); return Promise.resolve(true); }
      });

      // ------------------------------------------------------------------------------------------
      // Telemetry: points (state) and events.

      const isPoint = (o) => o.type === 'parasim.telemetry';
      const isEvents = (o) => o.type === 'parasim.events';
      const eventDatum = (e) => ({ utc: e.utc, event: e.name, kind: e.kind, parachute_name: e.parachute_name,
        sim_time_s: e.sim_time_s, altitude_m: e.altitude_m, load_factor_g: e.load_factor_g,
        riser_force_N: e.riser_force_N, message: e.message });

      openmct.telemetry.addProvider({
        supportsRequest: (o) => isPoint(o) || isEvents(o),
        supportsSubscribe: (o) => isPoint(o) || isEvents(o),
        async request(o, opts = {}) {
          const { server, session, point } = o.parasim;
          const body = { op: 'history', server, session };
          if (opts.start !== undefined) body.start = opts.start;
          if (opts.end !== undefined) body.end = opts.end;
          if (isEvents(o)) {
            body.stream = 'events';
            const m = await gateway.request(body);
            return m.events.map(eventDatum);
          }
          body.points = [point];
          if (opts.strategy === 'latest') body.max_rows = 2;
          else body.max_rows = Math.min(opts.size || 5000, 20000);
          const m = await gateway.request(body);
          let rows = m.rows.filter((r) => r[1] !== null).map((r) => ({ utc: r[0], value: r[1] }));
          if (opts.strategy === 'latest') rows = rows.slice(-1);
          return rows;
        },
        subscribe(o, callback) {
          const { server, session, point } = o.parasim;
          if (isEvents(o)) {
            return gateway.subscribe({ key: `parasim/${server}/${session}/events` }, (m) => {
              (m.events || []).forEach((e) => callback(eventDatum(e)));
            });
          }
          return gateway.subscribe({ key: `parasim/${server}/${session}/state`, points: [point], rate_hz: rateHz },
            (m) => {
              for (const s of m.states || []) {
                const v = s.values[point];
                if (v === undefined || v === null) continue;
                const c = gateway.stats.points[point] || (gateway.stats.points[point] = { n: 0 });
                c.n++;
                c.last = v;
                c.utc = s.utc;
                callback({ utc: s.utc, value: v });
              }
            });
        }
      });

      // ------------------------------------------------------------------------------------------
      // The ground track: east (x) against north (y), the whole flight, then live.

      openmct.objectViews.addProvider({
        key: 'parasim.groundtrack',
        name: 'Ground track',
        cssClass: 'icon-image',
        canView: (o) => o.type === 'parasim.groundtrack',
        view(o) {
          let unsubscribe = null;
          let canvas = null;
          const track = [];
          const draw = () => {
            if (!canvas) return;
            const w = canvas.width = canvas.clientWidth || 400;
            const h = canvas.height = canvas.clientHeight || 300;
            const g = canvas.getContext('2d');
            g.fillStyle = '#222';
            g.fillRect(0, 0, w, h);
            g.fillStyle = '#aaa';
            g.font = '12px sans-serif';
            if (track.length === 0) {
              g.fillText('no position yet', 10, 20);
              return;
            }
            const xs = track.map((p) => p[1]), ys = track.map((p) => p[0]);
            const span = Math.max(Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys), 10);
            const cx = (Math.max(...xs) + Math.min(...xs)) / 2, cy = (Math.max(...ys) + Math.min(...ys)) / 2;
            const k = 0.85 * Math.min(w, h) / span;
            const X = (e) => w / 2 + (e - cx) * k, Y = (n) => h / 2 - (n - cy) * k;
            g.strokeStyle = '#4cf';
            g.lineWidth = 2;
            g.beginPath();
            track.forEach((p, i) => (i ? g.lineTo(X(p[1]), Y(p[0])) : g.moveTo(X(p[1]), Y(p[0]))));
            g.stroke();
            const last = track[track.length - 1];
            g.fillStyle = '#fc4';
            g.beginPath();
            g.arc(X(last[1]), Y(last[0]), 4, 0, 2 * Math.PI);
            g.fill();
            g.fillStyle = '#aaa';
            g.fillText(`N ${last[0].toFixed(0)} m  E ${last[1].toFixed(0)} m  (span ${span.toFixed(0)} m)`, 10, h - 10);
            g.fillText('N ↑', w - 30, 20);
          };
          return {
            show(element) {
              canvas = document.createElement('canvas');
              canvas.style.width = '100%';
              canvas.style.height = '100%';
              canvas.className = 'parasim-groundtrack';
              element.appendChild(canvas);
              const { server, session } = o.parasim;
              gateway.request({ op: 'history', server, session, points: ['north_m', 'east_m'], max_rows: 5000 })
                .then((m) => {
                  const live = track.splice(0);
                  for (const r of m.rows) if (r[1] !== null && r[2] !== null) track.push([r[1], r[2]]);
                  track.push(...live);
                  draw();
                }).catch(() => {});
              unsubscribe = gateway.subscribe({ key: `parasim/${server}/${session}/state`,
                points: ['north_m', 'east_m'], rate_hz: 4 }, (m) => {
                for (const s of m.states || []) track.push([s.values.north_m, s.values.east_m]);
                if (track.length > 20000) track.splice(0, track.length - 20000);
                draw();
              });
              draw();
            },
            destroy() {
              if (unsubscribe) unsubscribe();
              canvas = null;
            }
          };
        }
      });
    };
  }

  window.ParasimPlugin = ParasimPlugin;
})();
