// Classifies incoming WebSocket messages and builds outgoing ones (docs/protocol.md).
// No DOM dependency.
import { ProtocolError } from './errors.js';

export const PROTOCOL_VERSION = 1;

// Returns {kind:'binary', data} | {kind:'json', msg} | {kind:'bvh', text}.
// A text message is JSON exactly when it starts with '{' (a BVH message never does).
export function classify(data) {
  if (typeof data !== 'string') return { kind: 'binary', data };
  if (data.charCodeAt(0) === 123 /* { */) {
    let msg;
    try { msg = JSON.parse(data); } catch (e) {
      throw new ProtocolError(`not valid JSON (${e.message})`, { what: 'text message' });
    }
    if (msg === null || typeof msg !== 'object' || typeof msg.type !== 'string') {
      throw new ProtocolError("JSON message without a string 'type'", { what: 'text message' });
    }
    return { kind: 'json', msg };
  }
  return { kind: 'bvh', text: data };
}

// Checks the fields of `hello` the viewer relies on; returns a normalised copy.
export function checkHello(msg) {
  if (msg.protocol !== PROTOCOL_VERSION) {
    throw new ProtocolError(`server speaks protocol ${msg.protocol}, this viewer speaks ${PROTOCOL_VERSION}`, { what: 'hello' });
  }
  if (!Array.isArray(msg.sensors)) throw new ProtocolError("'sensors' must be an array", { what: 'hello' });
  return {
    server: String(msg.server ?? ''),
    rate: Number(msg.rate) || 200,
    source: msg.source ?? { kind: 'unknown', state: 'unknown', uri: '' },
    sensors: msg.sensors.map((s, i) => ({ name: String(s.name ?? `S${i + 1}`), role: String(s.role ?? ''), channel: s.channel ?? i + 1 })),
    referenceSensors: Array.isArray(msg.reference_sensors) ? msg.reference_sensors.map(String) : [],
    rig: msg.rig ?? null,
    streams: Array.isArray(msg.streams) ? msg.streams : ['coils', 'status'],
    tokenRequired: Boolean(msg.control && msg.control.token_required),
    // false: the server takes no commands (a viewer token without a control token).
    commandsEnabled: !(msg.control && msg.control.enabled === false),
    replay: msg.replay ?? null,
    coordinates: typeof msg.coordinates === 'string' ? msg.coordinates : 'head',
  };
}

// Normalises a `status` message (docs/protocol.md "status") into the fields the status bar and
// the controls use. Missing parts (older servers, live sources) become null / 0 / ''.
export function parseStatus(msg) {
  const o = (v) => (v && typeof v === 'object' ? v : {});
  const n = (v, d = 0) => (typeof v === 'number' ? v : d);
  const src = o(msg.source), ctr = o(src.counters), pipe = o(msg.pipeline), lat = o(msg.latency_ms);
  const rec = o(msg.recording), cl = o(msg.client);
  const rp = msg.replay && typeof msg.replay === 'object' ? msg.replay : null;
  return {
    tSent: n(msg.t_sent, NaN),
    sourceState: String(src.state ?? ''), sourceReason: String(src.reason ?? ''), sourceKind: String(src.kind ?? ''),
    sourceFrames: n(ctr.frames), gaps: n(ctr.gaps), crcErrors: n(ctr.crc_errors), resyncs: n(ctr.resyncs), reconnects: n(ctr.reconnects),
    pipelineFrames: n(pipe.frames), queueDrops: n(pipe.queue_drops), solverFailures: n(pipe.solver_failures),
    processingP50Ms: n(lat.processing_p50, NaN), processingP99Ms: n(lat.processing_p99, NaN),
    recording: { active: Boolean(rec.active), dir: String(rec.dir ?? ''), sweep: String(rec.sweep ?? ''), frames: n(rec.frames) },
    replay: rp ? { paused: Boolean(rp.paused), speed: n(rp.speed, 1), positionS: n(rp.position_s), durationS: n(rp.duration_s) } : null,
    clientSent: n(cl.sent), clientSkipped: n(cl.skipped), clientRate: n(cl.rate, NaN),
  };
}

// The live palate estimate, `{"type":"palate","source":"live","points_mm":[[x,y,z],...],
// "samples":N}` (sent at most once a second to subscribed clients): the midsagittal (x, z)
// pairs anterior to posterior as a Float32Array, or a ProtocolError when the shape is wrong.
export function parsePalateMessage(msg) {
  const pts = msg.points_mm;
  if (!Array.isArray(pts)) throw new ProtocolError("'points_mm' must be an array of [x, y, z]", { what: 'palate' });
  const xz = new Float32Array(pts.length * 2);
  pts.forEach((p, i) => {
    if (!Array.isArray(p) || p.length !== 3 || !p.every((v) => typeof v === 'number' && Number.isFinite(v))) {
      throw new ProtocolError(`'points_mm[${i}]' must be [x, y, z] of finite numbers`, { what: 'palate' });
    }
    xz[2 * i] = p[0]; xz[2 * i + 1] = p[2];
  });
  return { source: String(msg.source ?? 'live'), samples: typeof msg.samples === 'number' ? msg.samples : 0, contour: orderAnteriorFirst(xz) };
}

// Contours are drawn anterior (large x) to posterior; a reversed list is flipped.
function orderAnteriorFirst(xz) {
  const n = xz.length / 2;
  if (n < 2 || xz[0] >= xz[2 * (n - 1)]) return xz;
  const out = new Float32Array(xz.length);
  for (let i = 0; i < n; i++) { out[2 * i] = xz[2 * (n - 1 - i)]; out[2 * i + 1] = xz[2 * (n - 1 - i) + 1]; }
  return out;
}

export function subscribeMessage({ streams, format = 'binary', rate, meshEncoding = 'float32' }) {
  const m = { type: 'subscribe', streams, format };
  if (rate) m.rate = rate;
  if (streams.includes('mesh')) m.mesh_encoding = meshEncoding;
  return JSON.stringify(m);
}

export function pingMessage(tClient) { return JSON.stringify({ type: 'ping', t_client: tClient }); }

export function commandMessage(id, name, args = {}, token = undefined) {
  const m = { type: 'command', id, name, args };
  if (token) m.token = token;
  return JSON.stringify(m);
}

// Mesh topology from GET /api/mesh. Vertices may be flat [x,y,z,...] or nested [[x,y,z],...];
// triangles flat or nested likewise. Returns typed arrays; throws when the shape is wrong.
export function parseMeshTopology(json) {
  const part = (name, required) => {
    const p = json[name];
    if (!p) {
      if (required) throw new ProtocolError(`'${name}' is missing`, { what: '/api/mesh' });
      return null;
    }
    const vertices = Float32Array.from(flatten(p.vertices, `${name}.vertices`));
    const triangles = Uint32Array.from(flatten(p.triangles ?? [], `${name}.triangles`));
    if (vertices.length % 3) throw new ProtocolError(`'${name}.vertices' has ${vertices.length} numbers, not a multiple of 3`, { what: '/api/mesh' });
    if (triangles.length % 3) throw new ProtocolError(`'${name}.triangles' has ${triangles.length} indices, not a multiple of 3`, { what: '/api/mesh' });
    const nv = vertices.length / 3;
    for (let i = 0; i < triangles.length; i++) {
      if (triangles[i] >= nv) throw new ProtocolError(`'${name}.triangles[${i}]' = ${triangles[i]} is not below the vertex count ${nv}`, { what: '/api/mesh' });
    }
    return { vertices, triangles, vertexCount: nv };
  };
  let contour = null;
  if (Array.isArray(json.palate_contour) && json.palate_contour.length) {
    // [[x,z],...], [[x,y,z],...] or flat [x,z,...]: reduce to midsagittal (x, z) pairs.
    const c = json.palate_contour;
    if (Array.isArray(c[0])) contour = Float32Array.from(c.flatMap((p) => (p.length >= 3 ? [p[0], p[2]] : [p[0], p[1]])));
    else contour = Float32Array.from(c);
    contour = orderAnteriorFirst(contour);
  }
  return { tongue: part('tongue', true), jaw: part('jaw', false), palate: part('palate', false), palateContour: contour };
}

function flatten(v, name) {
  if (!Array.isArray(v)) throw new ProtocolError(`'${name}' must be an array`, { what: '/api/mesh' });
  const out = Array.isArray(v[0]) ? v.flat() : v;
  for (let i = 0; i < out.length; i++) {
    if (typeof out[i] !== 'number' || !Number.isFinite(out[i])) throw new ProtocolError(`'${name}' element ${i} is not a finite number`, { what: '/api/mesh' });
  }
  return out;
}
