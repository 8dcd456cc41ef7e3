// Development stand-in for `emalive serve`: serves web-client/dist/ and speaks protocol v1
// (docs/protocol.md) with a synthetic, moving tongue. For development and screenshots only; the
// end-to-end tests (tests/e2e/) run against the real server.
//   node dev/mock-server.mjs [--port 8090] [--host 127.0.0.1] [--dist DIR] [--control-token T]
//                            [--no-rig] [--fail-sensor NAME]
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { join, normalize, extname, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { WebSocketServer } from 'ws';
import * as enc from './protocol_encoder.mjs';
import * as syn from './synthetic.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => { const i = args.indexOf(`--${name}`); return i >= 0 ? args[i + 1] : dflt; };
const flag = (name) => args.includes(`--${name}`);
const here = dirname(fileURLToPath(import.meta.url));
const PORT = Number(opt('port', 8090));
const HOST = opt('host', '127.0.0.1');
const DIST = resolve(opt('dist', join(here, '..', 'dist')));
const CONTROL_TOKEN = opt('control-token', '');
const RATE = 200;
const DURATION_S = 60;
const WITH_RIG = !flag('no-rig');

const tongue = syn.makeTongue();
const jawMesh = syn.makeArch({ z0: -19, height: 12, thickness: 7 });
const upperArch = syn.makeArch({ z0: -1, height: 8, thickness: 7, depth: 56, halfWidth: 26 });
const palate = syn.makePalate();
const deform = new syn.SyntheticTongue(tongue);
const bounds = (() => {
  const b = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  for (let i = 0; i < tongue.vertices.length; i++) { const a = i % 3; b[a] = Math.min(b[a], tongue.vertices[i]); b[a + 3] = Math.max(b[a + 3], tongue.vertices[i]); }
  return b.map((x, i) => (i < 3 ? x - 20 : x + 20));
})();
const names = syn.SENSORS.map((s) => s.name);
const failSensor = opt('fail-sensor', 'SPARE');

const source = { paused: false, speed: 1, position: 0, frame: 0, acc: 0, lastTick: performance.now() };
const recording = { active: false, dir: '', sweep: '', frames: 0 };
const counters = { frames: 0 };

function hello() {
  return {
    type: 'hello', server: 'emalive-mock 0.1.0', protocol: 1,
    source: { uri: 'synthetic:mock', kind: 'replay', state: 'streaming' }, rate: RATE,
    sensors: syn.SENSORS, reference_sensors: ['REF_L', 'REF_R', 'NOSE', 'UI'],
    rig: WITH_RIG ? { name: 'synthetic', mesh: '/api/mesh', tongue_vertices: tongue.vertices.length / 3, jaw_vertices: jawMesh.vertices.length / 3 } : null,
    streams: WITH_RIG ? ['coils', 'bvh', 'mesh', 'status'] : ['coils', 'bvh', 'status'],
    control: { token_required: CONTROL_TOKEN !== '' },
    replay: { duration_s: DURATION_S, seekable: true },
  };
}

function meshJson() {
  const part = (m) => ({ vertices: Array.from(m.vertices, (x) => Math.round(x * 1000) / 1000), triangles: Array.from(m.triangles) });
  // the upper arch is folded into the palate mesh (maxilla) for the demo
  const nv = palate.vertices.length / 3;
  const pal = { vertices: [...palate.vertices, ...upperArch.vertices], triangles: [...palate.triangles, ...Array.from(upperArch.triangles, (i) => i + nv)] };
  return { tongue: part(tongue), jaw: part(jawMesh), palate: part({ vertices: Float32Array.from(pal.vertices), triangles: Uint32Array.from(pal.triangles) }), palate_contour: palate.contour };
}

// One synthetic frame at file position `frame`.
function frameAt(frame) {
  const t = frame / RATE;
  const m = syn.motionAt(t);
  const jaw = syn.jawMatrix(m.jawDeg);
  const coils = deform.coils(m);
  const incisor = syn.transformPoint(jaw, [1, 0, -17]);
  const lowerLip = syn.transformPoint(jaw, [10, 0, -21 - m.lips]);
  const axisOf = (k) => { const a = [0.15 * Math.sin(t * 3 + k), 0.2 * Math.cos(t * 2 + k), 1]; const l = Math.hypot(...a); return a.map((x) => x / l); };
  const pos = [coils[0], coils[1], coils[2], incisor, [11, 0, 8 + 0.4 * m.lips], lowerLip, [coils[1][0] - 4, 14, coils[1][2] - 3],
    [-80, 52, 12], [-80, -52, 12], [22, 0, 34], [0, 0, 0], [0, 0, 0]];
  const sensors = pos.map((p, k) => ({ pos: p, axis: axisOf(k), rms: 2 + Math.abs(Math.sin(t + k)) * (k < 3 ? 6 : 2), status: 'ok' }));
  const s = names.indexOf(failSensor);
  if (s >= 0) sensors[s].status = 'missing';
  if (Math.floor(t * 2) % 9 === 4) sensors[6].status = 'failed';
  if (Math.floor(t * 5) % 13 === 3) sensors[2].status = 'recovered';
  return { t, jaw, sensors, motion: m };
}

// ---------- HTTP
const TYPES = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.css': 'text/css', '.json': 'application/json', '.svg': 'image/svg+xml', '.png': 'image/png', '.ico': 'image/x-icon', '.map': 'application/json' };
const server = createServer(async (req, res) => {
  const url = new URL(req.url, 'http://x');
  if (url.pathname === '/api/session') return json(res, hello());
  if (url.pathname === '/api/mesh') return WITH_RIG ? json(res, meshJson()) : (res.writeHead(404), res.end('no rig'));
  if (url.pathname === '/healthz') return res.writeHead(200, { 'content-type': 'text/plain' }), res.end('ok');
  let p = normalize(decodeURIComponent(url.pathname)).replace(/^(\.\.[/\\])+/, '');
  if (p === '/' || p === '') p = '/index.html';
  const file = join(DIST, p);
  if (!file.startsWith(DIST)) return res.writeHead(404), res.end();
  try {
    if (!(await stat(file)).isFile()) throw new Error('not a file');
    res.writeHead(200, { 'content-type': TYPES[extname(file)] || 'application/octet-stream' });
    res.end(await readFile(file));
  } catch { res.writeHead(404, { 'content-type': 'text/plain' }); res.end(`not found: ${p} (did you run npm run build?)`); }
});
const json = (res, obj) => { res.writeHead(200, { 'content-type': 'application/json', 'access-control-allow-origin': '*' }); // CORS: for vite dev (npm run dev) only
  res.end(JSON.stringify(obj)); };

// ---------- WebSocket
const wss = new WebSocketServer({ server });
const clients = new Set();
wss.on('connection', (ws) => {
  const c = { ws, streams: [], format: 'binary', k: 1, meshEncoding: 'float32', encoder: null, sent: 0, skipped: 0, bvhLast: [], rateWanted: RATE };
  clients.add(c);
  ws.send(JSON.stringify(hello()));
  ws.on('message', (data, isBinary) => {
    if (isBinary) return ws.close(1003, 'binary messages are not accepted');
    let m;
    try { m = JSON.parse(String(data)); } catch { return ws.send(JSON.stringify({ type: 'error', code: 'bad_json', message: 'not JSON' })); }
    if (m.type === 'ping') return ws.send(JSON.stringify({ type: 'pong', t_client: m.t_client, t_server: Date.now() / 1000 }));
    if (m.type === 'subscribe') {
      if (!Array.isArray(m.streams)) return ws.send(JSON.stringify({ type: 'error', code: 'bad_message', message: "subscribe: 'streams' must be an array of strings" }));
      c.streams = m.streams; c.format = m.format || 'binary'; c.rateWanted = m.rate || RATE;
      c.k = Math.max(1, Math.round(RATE / c.rateWanted)); c.meshEncoding = m.mesh_encoding || 'float32';
      c.encoder = new enc.Int16MeshEncoder(bounds, 30);
      ws.send(JSON.stringify(status(c)));
      if (c.streams.includes('bvh')) ws.send(enc.bvhHeader(names, c.k / RATE));
      return;
    }
    if (m.type === 'command') return command(c, m);
    ws.send(JSON.stringify({ type: 'error', code: 'unknown_type', message: `unknown type '${m.type}'` }));
  });
  ws.on('close', () => clients.delete(c));
  ws.on('error', () => clients.delete(c));
});

function command(c, m) {
  const ack = (ok, result, error) => c.ws.send(JSON.stringify(ok ? { type: 'ack', id: m.id, ok, result } : { type: 'ack', id: m.id, ok, error }));
  if (CONTROL_TOKEN && m.token !== CONTROL_TOKEN) {
    c.ws.send(JSON.stringify({ type: 'error', code: 'unauthorized', message: `command '${m.name}' needs the control token` }));
    return ack(false, null, 'unauthorized: wrong or missing control token');
  }
  const a = m.args || {};
  switch (m.name) {
    case 'pause': source.paused = true; break;
    case 'resume': source.paused = false; source.lastTick = performance.now(); break;
    case 'seek':
      if (!(a.position_s >= 0) || a.position_s > DURATION_S) return ack(false, null, `seek position ${a.position_s} s is beyond the end (${DURATION_S} s)`);
      source.frame = Math.round(a.position_s * RATE); for (const k of clients) k.encoder?.forceKeyframe(); break;
    case 'speed': if (!(a.factor >= 0)) return ack(false, null, 'speed: factor must be >= 0'); source.speed = a.factor; break;
    case 'record_start': Object.assign(recording, { active: true, dir: a.dir || '/tmp/emalive-mock', sweep: '0001.amp', frames: 0 }); break;
    case 'record_stop': recording.active = false; break;
    case 'capture_bind_pose': break;
    default: return ack(false, null, `unknown command '${m.name}'`);
  }
  ack(true, { paused: source.paused, speed: source.speed, position_s: source.frame / RATE, recording: recording.active });
  broadcastStatus();
}

function status(c) {
  return {
    type: 'status', t_sent: Date.now() / 1000,
    source: { state: source.paused ? 'streaming' : 'streaming', reason: '', kind: 'replay', counters: { frames: counters.frames, gaps: 0, crc_errors: 0, resyncs: 0, reconnects: 0 } },
    pipeline: { frames: counters.frames, queue_drops: 0, solver_failures: 0 },
    latency_ms: { processing_p50: 0.2, processing_p99: 0.5, send_p50: 0.05, send_p99: 0.2 },
    recording: { ...recording },
    replay: { paused: source.paused, speed: source.speed, position_s: source.frame / RATE, duration_s: DURATION_S },
    client: { sent: c.sent, skipped: c.skipped, rate: Math.round(RATE / c.k) },
  };
}
function broadcastStatus() { for (const c of clients) if (c.streams.includes('status')) c.ws.send(JSON.stringify(status(c))); }
setInterval(broadcastStatus, 1000);

function emit(frame) {
  const f = frameAt(frame);
  const now = Date.now() / 1000;
  const meta = { seq: frame, tDevice: f.t, tReceived: now - 0.0004, tProcessed: now - 0.0001, tSent: now };
  let mesh = null;
  for (const c of clients) {
    if (frame % c.k !== 0 || c.streams.length === 0) continue;
    if (c.ws.bufferedAmount > 2e6) { c.skipped++; c.encoder?.forceKeyframe(); continue; }
    if (c.streams.includes('coils')) c.ws.send(c.format === 'json' ? enc.coilsJson(meta, names, f.sensors) : enc.encodeCoils(meta, f.sensors));
    if (c.streams.includes('bvh')) c.ws.send(enc.bvhLine(f.sensors, c.bvhLast));
    if (WITH_RIG && c.streams.includes('mesh')) {
      mesh ??= deform.apply(f.motion);
      c.ws.send(c.meshEncoding === 'int16' ? c.encoder.encode(meta, mesh, f.jaw).buf : enc.encodeMeshFloat32(meta, mesh, f.jaw));
    }
    c.sent++;
  }
  counters.frames++;
  if (recording.active) recording.frames++;
}

setInterval(() => {
  const now = performance.now();
  const dt = (now - source.lastTick) / 1000;
  source.lastTick = now;
  if (source.paused) return;
  source.acc += dt * RATE * (source.speed === 0 ? 10 : source.speed);
  let n = Math.min(Math.floor(source.acc), 50);
  source.acc -= Math.floor(source.acc);
  while (n-- > 0) {
    emit(source.frame);
    source.frame = (source.frame + 1) % (DURATION_S * RATE);
  }
}, 4);

server.listen(PORT, HOST, () => console.log(`mock emalive server: http://${HOST}:${PORT}/ (dist: ${DIST})`));
for (const sig of ['SIGINT', 'SIGTERM']) process.on(sig, () => { for (const c of clients) c.ws.close(1001, 'server shutting down'); server.close(); process.exit(0); });
