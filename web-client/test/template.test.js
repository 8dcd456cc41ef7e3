// The template tongue (docs/biofeedback.md): the binary kind-3 template mesh (the kind-2 float32
// payload, always a keyframe) and the per-frame `template` JSON message as the server sends them,
// the `template` part of status and acks, and malformed input (a ProtocolError naming the byte
// offset or the field).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { MeshDecoder } from '../src/protocol/mesh_decoder.js';
import { readHeader, asDataView, KIND_TEMPLATE_MESH } from '../src/protocol/binary_header.js';
import { parseTemplateMessage, parseTemplateStatus, templateStartArgs } from '../src/protocol/template.js';
import { ProtocolError } from '../src/protocol/errors.js';
import { classify } from '../src/protocol/messages.js';
import * as enc from '../dev/protocol_encoder.mjs';

const meta = (seq) => ({ seq, tDevice: seq * 0.005, tReceived: 1765640000 + seq * 0.005, tProcessed: 1765640000.0002, tSent: 1765640000.0003 });
const V = 40;
const verts = (k) => Float64Array.from({ length: V * 3 }, (_, i) => -30 + (i % 17) + 0.5 * Math.sin(k + i));
const jaw = [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, -2];
// a kind-3 message: the kind-2 float32 message with the kind byte changed (what the server does)
const template3 = (seq, k = 0) => { const b = new Uint8Array(enc.encodeMeshFloat32(meta(seq), verts(k), jaw)); b[0] = 3; return b; };

// as the server sends it (captured from emalive serve, two of the twelve sensors)
const MSG = '{"loops":0,"sample":8,"sensors":[{"axis":[0.99387127161026,-0.002878011204302311,-0.11050626635551453],"name":"T1","pos":[-10.858833312988281,-0.3107673227787018,-8.302284240722656],"status":"ok"},{"axis":null,"name":"T2","pos":null,"status":"failed"}],"seq":1234,"t_device":6.17,"t_template":0.04,"type":"template"}';

test('kind 3: the template mesh decodes like a float32 mesh into its own decoder', () => {
  const d = new MeshDecoder(0, { kind: KIND_TEMPLATE_MESH });
  d.decode(template3(77, 1));
  assert.equal(d.header.kind, 3); assert.equal(d.header.seq, 77);
  assert.equal(d.vertexCount, V);
  const want = Float32Array.from(verts(1));
  assert.deepEqual(Array.from(d.positions), Array.from(want));
  assert.deepEqual(Array.from(d.jaw), jaw);
  assert.equal(d.keyframes, 1);
  // every message is a keyframe: a second one replaces the vertices whole
  d.decode(template3(78, 2));
  assert.deepEqual(Array.from(d.positions), Array.from(Float32Array.from(verts(2))));
  // the header reader accepts kind 3
  assert.equal(readHeader(asDataView(template3(5))).kind, 3);
});

const malformed = [
  ['a kind-3 message to the live mesh decoder', () => new MeshDecoder(0), () => template3(1), 0, 'kind 3 is not mesh (2)'],
  ['a kind-2 message to the template decoder', () => new MeshDecoder(0, { kind: 3 }), () => new Uint8Array(enc.encodeMeshFloat32(meta(1), verts(0), jaw)), 0, 'kind 2 is not template mesh (3)'],
  ['int16 flag on a template mesh', () => new MeshDecoder(0, { kind: 3 }), () => {
    const e = new enc.Int16MeshEncoder([-65, -12, -32, 5, 12, -5], 30);
    const b = new Uint8Array(e.encode(meta(1), verts(0), jaw).buf); b[0] = 3; return b;
  }, 2, 'a template mesh is a float32 keyframe'],
  ['keyframe flag missing', () => new MeshDecoder(0, { kind: 3 }), () => { const b = template3(1); new DataView(b.buffer).setUint16(2, 0, true); return b; }, 2, 'flags 0x0'],
  ['vertex count disagrees with the payload', () => new MeshDecoder(0, { kind: 3 }), () => { const b = template3(1); new DataView(b.buffer).setUint32(48, V + 2, true); return b; }, 48, `${V + 2} float32 vertices`],
  ['truncated (payload length)', () => new MeshDecoder(0, { kind: 3 }), () => template3(1).slice(0, 48 + 80 + 12), 4, 'payload length'],
  ['payload shorter than the fixed part', () => new MeshDecoder(0, { kind: 3 }), () => {
    const b = template3(1).slice(0, 48 + 40); new DataView(b.buffer).setUint32(4, 40, true); return b;
  }, 48, 'shorter than the 80 fixed bytes'],
  ['unknown kind 4', () => new MeshDecoder(0, { kind: 3 }), () => { const b = template3(1); b[0] = 4; return b; }, 0, 'kind 4 is unknown'],
];
for (const [name, make, bytes, offset, contains] of malformed) {
  test(`malformed template mesh: ${name} → ProtocolError at byte ${offset}`, () => {
    assert.throws(() => make().decode(bytes()), (err) => {
      assert.ok(err instanceof ProtocolError, `not a ProtocolError: ${err}`);
      assert.equal(err.offset, offset, err.message);
      assert.ok(err.message.includes(contains), err.message);
      return true;
    });
  });
}

test('the template message as the server sends it', () => {
  const m = classify(MSG);
  assert.equal(m.kind, 'json'); assert.equal(m.msg.type, 'template');
  const t = parseTemplateMessage(m.msg);
  assert.equal(t.seq, 1234); assert.equal(t.tDevice, 6.17); assert.equal(t.tTemplate, 0.04); assert.equal(t.sample, 8); assert.equal(t.loop, 0);
  assert.equal(t.sensors.length, 2);
  assert.deepEqual(t.sensors[0].pos, [-10.858833312988281, -0.3107673227787018, -8.302284240722656]);
  assert.equal(t.sensors[0].status, 0); assert.equal(t.sensors[0].name, 'T1');
  // a failed sensor: no pose (null) → NaN, status failed (2)
  assert.ok(t.sensors[1].pos.every(Number.isNaN)); assert.equal(t.sensors[1].status, 2);
  // optional fields absent
  const min = parseTemplateMessage({ type: 'template', seq: 0, t_template: 0, sensors: [] });
  assert.ok(Number.isNaN(min.tDevice)); assert.equal(min.loop, 0); assert.equal(min.sample, 0);
  // a sensor without a pose but marked ok is counted as failed, never drawn at NaN
  assert.equal(parseTemplateMessage({ seq: 1, t_template: 0, sensors: [{ name: 'T1', pos: [null, 0, 0], status: 'ok' }] }).sensors[0].status, 2);
});

const bad = [
  ['no seq', { t_template: 0, sensors: [] }, "'seq'"],
  ['negative t_template', { seq: 1, t_template: -1, sensors: [] }, "'t_template'"],
  ['t_template a string', { seq: 1, t_template: '0.5', sensors: [] }, "'t_template'"],
  ['sensors not an array', { seq: 1, t_template: 0, sensors: {} }, "'sensors'"],
  ['a sensor not an object', { seq: 1, t_template: 0, sensors: [3] }, "'sensors[0]'"],
  ['a sensor without a name', { seq: 1, t_template: 0, sensors: [{ pos: [0, 0, 0] }] }, "'sensors[0].name'"],
  ['pos of two numbers', { seq: 1, t_template: 0, sensors: [{ name: 'T1', pos: [0, 0] }] }, "'sensors[0].pos'"],
  ['axis of strings', { seq: 1, t_template: 0, sensors: [{ name: 'T1', pos: [0, 0, 0], axis: ['a', 'b', 'c'] }] }, "'sensors[0].axis'"],
  ['an unknown status', { seq: 1, t_template: 0, sensors: [{ name: 'T1', pos: [0, 0, 0], status: 'great' }] }, "'sensors[0].status'"],
  ['loops a string', { seq: 1, t_template: 0, loops: 'yes', sensors: [] }, "'loops'"],
];
for (const [name, msg, field] of bad) {
  test(`malformed template message: ${name} → ProtocolError naming ${field}`, () => {
    assert.throws(() => parseTemplateMessage({ type: 'template', ...msg }), (err) => {
      assert.ok(err instanceof ProtocolError, `not a ProtocolError: ${err}`);
      assert.ok(err.message.startsWith('template: '), err.message);
      assert.ok(err.message.includes(field), err.message);
      return true;
    });
  });
}

test('status.template and the template acks', () => {
  // status while playing (loop: the loops played), the start ack (loop: the flag), stopped
  assert.deepEqual(parseTemplateStatus({ active: true, duration_s: 3.42, file: '0001.amp', loop: true, loops: 2, t_template: 1.15 }),
    { active: true, file: '0001.amp', durationS: 3.42, tTemplate: 1.15, loop: true, loops: 2 });
  const ack = parseTemplateStatus({ active: true, duration_s: 3.42, file: '0001.amp', loop: true });
  assert.equal(ack.loop, true); assert.ok(Number.isNaN(ack.tTemplate));
  const off = parseTemplateStatus({ active: false });
  assert.equal(off.active, false); assert.equal(off.file, ''); assert.ok(Number.isNaN(off.durationS)); assert.equal(off.loop, null);
  assert.equal(parseTemplateStatus(undefined), null);
  assert.equal(parseTemplateStatus([1]), null);
  assert.equal(parseTemplateStatus({ active: 'yes' }).active, false, 'only true is active');
});

test('template_start arguments', () => {
  assert.deepEqual(templateStartArgs(' 0001.amp ', true), { file: '0001.amp', loop: true });
  assert.deepEqual(templateStartArgs('model/0002.pos', 0), { file: 'model/0002.pos', loop: false });
  assert.throws(() => templateStartArgs('  '), (e) => e instanceof ProtocolError && /'file'/.test(e.message));
});
