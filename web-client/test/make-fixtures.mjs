// Writes test/fixtures/: binary frames encoded per docs/protocol.md by dev/protocol_encoder.mjs,
// BVH stream text, and manifest.json describing what each must decode to. The lead may replace
// these files with frames produced by the C++ encoders: keep manifest.json's format
// (docs/viewer.md "Fixtures").  Run: node test/make-fixtures.mjs
import { writeFileSync, mkdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dirname, join } from 'node:path';
import * as enc from '../dev/protocol_encoder.mjs';

const dir = join(dirname(fileURLToPath(import.meta.url)), 'fixtures');
mkdirSync(dir, { recursive: true });
const f32 = (x) => Math.fround(x);
const cases = [];
const write = (name, buf) => writeFileSync(join(dir, name), Buffer.from(buf));
const meta = (seq) => ({ seq, tDevice: seq * 0.005, tReceived: 1765640000 + seq * 0.005, tProcessed: 1765640000.0002 + seq * 0.005, tSent: 1765640000.0003 + seq * 0.005 });
const headerJson = (m) => ({ seq: m.seq, t_device: m.tDevice, t_received: m.tReceived, t_processed: m.tProcessed, t_sent: m.tSent });

// --- coils: 12 sensors, one failed, one missing, one recovered; a big seq (above 2^32)
const names = ['T1', 'T2', 'T3', 'JAW', 'UL', 'LL', 'T4', 'REF_L', 'REF_R', 'NOSE', 'UI', 'SPARE'];
const sensors = names.map((n, i) => {
  const a = [Math.sin(i), Math.cos(i) * 0.6, 0.3 + i * 0.01]; const l = Math.hypot(...a);
  return { pos: [-50 + 5.25 * i, (i % 3) - 1.5, -10 + 2.125 * i], axis: a.map((x) => x / l), rms: 1.5 + i * 0.25, status: 'ok' };
});
sensors[4].status = 'recovered'; sensors[6].status = 'failed'; sensors[11].status = 'missing';
for (const [name, m] of [['coils_12', meta(1234)], ['coils_12_bigseq', meta(2 ** 32 + 7)]]) {
  write(`${name}.bin`, enc.encodeCoils(m, sensors));
  cases.push({
    name, type: 'coils', files: [`${name}.bin`],
    expected: [{ ...headerJson(m), sensors: sensors.map((s, i) => {
      const bad = s.status === 'failed' || s.status === 'missing';
      return { name: names[i], pos: bad ? null : s.pos.map(f32), axis: bad ? null : s.axis.map(f32), rms: f32(s.rms), status: s.status };
    }) }],
  });
}
writeFileSync(join(dir, 'coils_12.json'), enc.coilsJson(meta(1234), names, sensors));
cases.push({ name: 'coils_12_json', type: 'coils_json', files: ['coils_12.json'], expected: cases[0].expected });

// --- mesh: a small deterministic "tongue" of 40 vertices, float32 then an int16 sequence
const V = 40;
const frameAt = (k) => {
  const p = new Float64Array(V * 3);
  for (let i = 0; i < V; i++) {
    p[i * 3] = -60 + 1.5 * i + 0.8 * Math.sin(0.3 * k + i);
    p[i * 3 + 1] = 10 * Math.cos(i * 0.7);
    p[i * 3 + 2] = -20 + 8 * Math.sin(i * 0.2) + 1.2 * Math.cos(0.5 * k + 0.1 * i);
  }
  return p;
};
const jawAt = (k) => { const a = (0.1 + 0.02 * k), c = Math.cos(a), s = Math.sin(a); return [c, 0, s, -82 * (1 - c) - 4 * s, 0, 1, 0, 0, -s, 0, c, 4 * (1 - c) + 82 * s]; };
{
  const m = meta(500), p = frameAt(0), jaw = jawAt(0);
  write('mesh_float32.bin', enc.encodeMeshFloat32(m, p, jaw));
  cases.push({ name: 'mesh_float32', type: 'mesh', files: ['mesh_float32.bin'], tolerance_mm: 0,
    expected: [{ ...headerJson(m), flags: 2, vertex_count: V, jaw: jaw.map(f32), positions: Array.from(p, f32) }] });
}
{
  const bounds = [-65, -12, -32, 5, 12, -5];
  const e = new enc.Int16MeshEncoder(bounds, 4);
  const files = [], expected = [];
  for (let k = 0; k < 6; k++) {
    const m = meta(600 + 3 * k), p = frameAt(k), jaw = jawAt(k);
    const { buf, delta } = e.encode(m, p, jaw);
    const name = `mesh_int16_${k}.bin`;
    write(name, buf); files.push(name);
    const q = enc.quantise(p, bounds);
    expected.push({ ...headerJson(m), flags: delta ? 5 : 3, vertex_count: V, jaw: jaw.map(f32),
      positions: Array.from(q, (qi, i) => bounds[i % 3] + ((qi + 32767) / 65534) * (bounds[i % 3 + 3] - bounds[i % 3])),
      original_positions: Array.from(p), bounds });
  }
  cases.push({ name: 'mesh_int16_sequence', type: 'mesh', files, tolerance_mm: 1e-4, expected });
}

// --- malformed messages: each must throw a ProtocolError naming the byte offset
const good = new Uint8Array(enc.encodeCoils(meta(1), sensors));
const bad = (name, bytes, decoder, offset, contains) => { write(name, bytes); cases.push({ name: name.replace('.bin', ''), type: 'error', decoder, files: [name], error: { offset, contains } }); };
bad('bad_truncated_header.bin', good.slice(0, 20), 'coils', 0, 'shorter than');
bad('bad_payload_length.bin', good.slice(0, good.length - 4), 'coils', 4, 'payload length');
{ const b = good.slice(); b[0] = 9; bad('bad_kind.bin', b, 'coils', 0, 'kind 9'); }
{ const b = good.slice(); b[1] = 2; bad('bad_version.bin', b, 'coils', 1, 'version 2'); }
{ const b = good.slice(); b[52 + 28] = 7; bad('bad_status.bin', b, 'coils', 80, 'status 7'); }
{ const b = good.slice(); new DataView(b.buffer).setUint16(48, 13, true); bad('bad_sensor_count.bin', b, 'coils', 48, '13 sensors'); }
{
  const e = new enc.Int16MeshEncoder([-65, -12, -32, 5, 12, -5], 30);
  e.encode(meta(1), frameAt(0), jawAt(0));
  const { buf } = e.encode(meta(2), frameAt(1), jawAt(1)); // a delta with no keyframe before it
  bad('bad_delta_first.bin', new Uint8Array(buf), 'mesh', 2, 'delta without');
  const b = new Uint8Array(enc.encodeMeshFloat32(meta(3), frameAt(0), jawAt(0)));
  new DataView(b.buffer).setUint32(48, V + 1, true);
  bad('bad_mesh_vertex_count.bin', b, 'mesh', 48, `${V + 1} float32 vertices`);
}

// --- BVH stream: header message + motion lines (EMA multi-root convention)
{
  const frames = [0, 1, 2].map((k) => sensors.map((s, i) => {
    const ax = [Math.sin(i + 0.3 * k), Math.cos(i) * 0.6, 0.3 - 0.2 * k]; const l = Math.hypot(...ax);
    return { pos: s.pos.map((x, a) => x + 0.5 * k * (a + 1)), axis: ax.map((x) => x / l), status: i === 6 && k === 1 ? 'failed' : 'ok' };
  }));
  const header = enc.bvhHeader(names, 1 / 60);
  const last = [];
  const lines = frames.map((fr) => enc.bvhLine(fr, last));
  writeFileSync(join(dir, 'stream_header.txt'), header);
  writeFileSync(join(dir, 'stream_lines.txt'), lines.join('\n') + '\n');
  writeFileSync(join(dir, 'session.bvh'), header.replace('Frames: 0', `Frames: ${lines.length}`) + '\n' + lines.join('\n') + '\n');
  // failed sensors repeat their last good pose in the BVH stream
  const held = [];
  const expected = frames.map((fr) => ({ sensors: fr.map((s, i) => {
    if (s.status === 'ok') held[i] = s; return { name: names[i], pos: held[i].pos, axis: held[i].axis };
  }) }));
  cases.push({ name: 'bvh_stream', type: 'bvh', files: ['stream_header.txt', 'stream_lines.txt'], frame_time: 1 / 60,
    tolerance_mm: 1e-3, tolerance_axis: 1e-5, expected });
  cases.push({ name: 'bvh_file', type: 'bvh_file', files: ['session.bvh'], frame_time: 1 / 60, tolerance_mm: 1e-3, tolerance_axis: 1e-5, expected });
}

writeFileSync(join(dir, 'manifest.json'), JSON.stringify({ format: 'emalive-viewer-fixtures/1', generator: 'web-client/test/make-fixtures.mjs (JS encoder per docs/protocol.md)', cases }));
console.log(`fixtures: ${cases.length} cases written to ${dir}`);
