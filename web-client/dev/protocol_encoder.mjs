// Encoder for protocol v1 binary messages, written from docs/protocol.md for the mock server,
// the malformed-input unit tests and the benchmark. The real encoders are the server's, in C++;
// the decoders are checked against their output in test/stream_fixtures.test.js.

export const HEADER_BYTES = 48;

export function writeHeader(view, { kind, flags = 0, payload, seq, tDevice, tReceived, tProcessed, tSent }) {
  view.setUint8(0, kind);
  view.setUint8(1, 1);
  view.setUint16(2, flags, true);
  view.setUint32(4, payload, true);
  view.setUint32(8, seq % 4294967296, true);
  view.setUint32(12, Math.floor(seq / 4294967296), true);
  view.setFloat64(16, tDevice, true);
  view.setFloat64(24, tReceived, true);
  view.setFloat64(32, tProcessed, true);
  view.setFloat64(40, tSent, true);
}

const STATUS = { ok: 0, recovered: 1, failed: 2, missing: 3 };

// sensors: [{pos:[3]|null, axis:[3]|null, rms, status:'ok'|...}]
export function encodeCoils(meta, sensors) {
  const payload = 4 + 32 * sensors.length;
  const buf = new ArrayBuffer(HEADER_BYTES + payload);
  const v = new DataView(buf);
  writeHeader(v, { ...meta, kind: 1, flags: 0, payload });
  v.setUint16(48, sensors.length, true);
  v.setUint16(50, 0, true);
  sensors.forEach((s, i) => {
    const o = 52 + 32 * i;
    const bad = s.status === 'failed' || s.status === 'missing';
    for (let k = 0; k < 3; k++) {
      v.setFloat32(o + 4 * k, bad || !s.pos ? NaN : s.pos[k], true);
      v.setFloat32(o + 12 + 4 * k, bad || !s.axis ? NaN : s.axis[k], true);
    }
    v.setFloat32(o + 24, s.rms, true);
    v.setUint8(o + 28, STATUS[s.status]);
  });
  return buf;
}

export function coilsJson(meta, names, sensors) {
  return JSON.stringify({
    type: 'coils', seq: meta.seq, t_device: meta.tDevice, t_received: meta.tReceived,
    t_processed: meta.tProcessed, t_sent: meta.tSent,
    sensors: sensors.map((s, i) => {
      const bad = s.status === 'failed' || s.status === 'missing';
      return { name: names[i], pos: bad ? null : s.pos, axis: bad ? null : s.axis, rms: s.rms, status: s.status };
    }),
  });
}

function meshPrefix(meta, flags, v, jaw, bounds, bytesPerValue) {
  const payload = 80 + v * 3 * bytesPerValue;
  const buf = new ArrayBuffer(HEADER_BYTES + payload);
  const view = new DataView(buf);
  writeHeader(view, { ...meta, kind: 2, flags, payload });
  view.setUint32(48, v, true);
  view.setUint32(52, 0, true);
  for (let i = 0; i < 12; i++) view.setFloat32(56 + 4 * i, jaw[i], true);
  for (let i = 0; i < 6; i++) view.setFloat32(104 + 4 * i, bounds ? bounds[i] : 0, true);
  return { buf, view };
}

export function encodeMeshFloat32(meta, positions, jaw) {
  const v = positions.length / 3;
  const { buf, view } = meshPrefix(meta, 2, v, jaw, null, 4);
  for (let i = 0; i < positions.length; i++) view.setFloat32(128 + 4 * i, positions[i], true);
  return buf;
}

// q in [-32767, 32767]: value = min + (q + 32767) / 65534 * (max - min)
export function quantise(positions, bounds, out = new Int16Array(positions.length)) {
  for (let i = 0; i < positions.length; i++) {
    const a = i % 3, lo = bounds[a], hi = bounds[a + 3];
    const f = hi > lo ? (positions[i] - lo) / (hi - lo) : 0;
    out[i] = Math.max(-32767, Math.min(32767, Math.round(f * 65534 - 32767)));
  }
  return out;
}

// Per-client int16 encoder state: a keyframe first, every `keyframeEvery` messages, after a
// skip (forceKeyframe) and whenever a delta would not fit in int16.
export class Int16MeshEncoder {
  constructor(bounds, keyframeEvery = 30) {
    this.bounds = bounds; this.keyframeEvery = keyframeEvery; this.prev = null; this.count = 0;
  }
  forceKeyframe() { this.prev = null; }
  encode(meta, positions, jaw) {
    const q = quantise(positions, this.bounds);
    const v = positions.length / 3;
    let delta = this.prev !== null && this.count % this.keyframeEvery !== 0 && this.prev.length === q.length;
    if (delta) {
      for (let i = 0; i < q.length; i++) {
        const d = q[i] - this.prev[i];
        if (d > 32767 || d < -32768) { delta = false; break; }
      }
    }
    const { buf, view } = meshPrefix(meta, delta ? 1 | 4 : 1 | 2, v, jaw, this.bounds, 2);
    for (let i = 0; i < q.length; i++) view.setInt16(128 + 2 * i, delta ? q[i] - this.prev[i] : q[i], true);
    this.prev = q; this.count++;
    return { buf, delta };
  }
}

// ---- BVH (EMA multi-root convention: one ROOT per coil, six channels, End Site axis) ----
export const BVH_END_SITE = [0, 0, -1];

export function bvhHeader(names, frameTime) {
  let s = 'HIERARCHY\n';
  for (const n of names) {
    s += `ROOT ${n}\n{\n\tOFFSET 0.000000 0.000000 0.000000\n\tCHANNELS 6 XPosition YPosition ZPosition XRotation YRotation ZRotation\n`;
    s += `\tEnd Site\n\t{\n\t\tOFFSET ${BVH_END_SITE.map((x) => x.toFixed(6)).join(' ')}\n\t}\n}\n`;
  }
  return `${s}MOTION\nFrames: 0\nFrame Time: ${frameTime.toFixed(6)}`;
}

// Euler angles (deg) X, Y, Z with R = Rx·Ry·Rz = shortest arc from the End Site axis onto `axis`.
export function bvhAngles(axis) {
  const e = BVH_END_SITE;
  const R = shortestArc(e, axis);
  const b = Math.asin(Math.max(-1, Math.min(1, R[2])));
  const a = Math.atan2(-R[5], R[8]);
  const c = Math.atan2(-R[1], R[0]);
  return [a, b, c].map((x) => (x * 180) / Math.PI);
}

export function shortestArc(from, to) {
  const n = Math.hypot(...to);
  const t = to.map((x) => x / n);
  const v = [from[1] * t[2] - from[2] * t[1], from[2] * t[0] - from[0] * t[2], from[0] * t[1] - from[1] * t[0]];
  const c = from[0] * t[0] + from[1] * t[1] + from[2] * t[2];
  if (c < -0.999999) { // opposite: rotate 180 degrees about any perpendicular (x here, e is z-ish)
    return [1, 0, 0, 0, -1, 0, 0, 0, -1];
  }
  const k = 1 / (1 + c);
  const [x, y, z] = v;
  return [
    1 - k * (y * y + z * z), -z + k * x * y, y + k * x * z,
    z + k * x * y, 1 - k * (x * x + z * z), -x + k * y * z,
    -y + k * x * z, x + k * y * z, 1 - k * (x * x + y * y),
  ];
}

// sensors: [{pos, axis, status}] -> one motion line (failed sensors repeat `last`).
export function bvhLine(sensors, last = []) {
  const vals = [];
  sensors.forEach((s, i) => {
    const ok = s.status === 'ok' || s.status === 'recovered';
    const pos = ok ? s.pos : (last[i]?.pos ?? [0, 0, 0]);
    const axis = ok ? s.axis : (last[i]?.axis ?? BVH_END_SITE);
    if (ok) last[i] = { pos, axis };
    vals.push(...pos, ...bvhAngles(axis));
  });
  return vals.map((x) => x.toFixed(4)).join(' ');
}
