// The decode benchmark body, shared by Node and Chromium (no Node or DOM APIs): µs per message
// for mesh frames of the demo tongue (~3 k vertices) and a 10 k-vertex mesh in float32, int16
// keyframe and int16 delta encodings, plus a 12-sensor coils frame and a BVH motion line.
import { MeshDecoder } from '../src/protocol/mesh_decoder.js';
import { CoilFrame, decodeCoils } from '../src/protocol/coils_decoder.js';
import { BvhStream } from '../src/protocol/bvh.js';
import { sliceMesh } from '../src/geom/slice.js';
import * as enc from '../dev/protocol_encoder.mjs';
import * as syn from '../dev/synthetic.mjs';

// Runs fn over the messages repeatedly; returns the median of `rounds` per-message means (µs).
function time(now, fn, messages, rounds = 7, minMs = 150) {
  for (let i = 0; i < 200; i++) fn(messages[i % messages.length]); // warm-up (JIT)
  const per = [];
  for (let r = 0; r < rounds; r++) {
    let n = 0; const t0 = now();
    let t = t0;
    while (t - t0 < minMs) { for (let k = 0; k < messages.length; k++) fn(messages[k]); n += messages.length; t = now(); }
    per.push(((t - t0) * 1000) / n);
  }
  per.sort((a, b) => a - b);
  return per[Math.floor(per.length / 2)];
}

export function runDecodeBench(now) {
  const out = [];
  const meta = (seq) => ({ seq, tDevice: seq / 200, tReceived: 1.7e9, tProcessed: 1.7e9, tSent: 1.7e9 });
  for (const [label, rings, around] of [['demo tongue', 60, 52], ['10k mesh', 100, 100]]) {
    const tongue = syn.makeTongue(rings, around);
    const deform = new syn.SyntheticTongue(tongue);
    const V = tongue.vertices.length / 3;
    const frames = [];
    for (let k = 0; k < 30; k++) { const m = syn.motionAt(k / 60); frames.push({ pos: Float32Array.from(deform.apply(m)), jaw: syn.jawMatrix(m.jawDeg) }); }
    const bounds = [-110, -45, -70, 20, 45, 30];
    const f32 = frames.map((f, k) => enc.encodeMeshFloat32(meta(k), f.pos, f.jaw));
    const e = new enc.Int16MeshEncoder(bounds, 1000);
    const i16 = frames.map((f, k) => e.encode(meta(k), f.pos, f.jaw));
    const key = i16[0].buf, deltas = i16.slice(1).map((x) => x.buf);
    const dec = new MeshDecoder(V);
    out.push({ case: `${label} (${V} vertices) float32`, bytes: f32[0].byteLength, us: time(now, (m) => dec.decode(m), f32) });
    out.push({ case: `${label} (${V} vertices) int16 keyframe`, bytes: key.byteLength, us: time(now, (m) => dec.decode(m), [key]) });
    // deltas must follow their keyframe: decode the keyframe, then the 29 deltas, in a loop
    const seqMsgs = [key, ...deltas];
    out.push({ case: `${label} (${V} vertices) int16 key+deltas`, bytes: deltas[0].byteLength, us: time(now, (m) => dec.decode(m), seqMsgs) });
    const segs = new Float32Array((tongue.triangles.length / 3) * 4);
    out.push({ case: `${label} (${V} vertices) midsagittal slice`, bytes: 0, us: time(now, () => sliceMesh(dec.positions, tongue.triangles, segs), [0]) });
  }
  const sensors = syn.SENSORS.map((s, i) => ({ pos: [i, 2 * i, 3 * i], axis: [0, 0, 1], rms: 1, status: 'ok' }));
  const coils = enc.encodeCoils(meta(1), sensors);
  const frame = new CoilFrame(12);
  out.push({ case: 'coils 12 sensors binary', bytes: coils.byteLength, us: time(now, (m) => decodeCoils(m, frame), [coils]) });
  const bvh = new BvhStream();
  bvh.push(enc.bvhHeader(syn.SENSORS.map((s) => s.name), 1 / 60));
  const line = enc.bvhLine(sensors, []);
  out.push({ case: 'BVH motion line 12 roots (parse + pose)', bytes: line.length, us: time(now, (m) => bvh.push(m), [line]) });
  return out;
}
