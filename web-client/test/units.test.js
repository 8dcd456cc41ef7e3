// Unit tests of the DOM-free modules beyond the fixtures: BVH grammar corner cases, the Euler
// convention, the midsagittal slice, contour distance, clock sync, message classification,
// mesh topology parsing and the int16 delta state machine.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { parseBvhHeader, parseMotionLine, evaluatePose, BvhStream } from '../src/protocol/bvh.js';
import { sliceMesh, contourDistance } from '../src/geom/slice.js';
import { ClockSync } from '../src/protocol/clock.js';
import { classify, checkHello, parseMeshTopology, subscribeMessage } from '../src/protocol/messages.js';
import { MeshDecoder, applyJaw } from '../src/protocol/mesh_decoder.js';
import { ProtocolError } from '../src/protocol/errors.js';
import { Int16MeshEncoder, encodeMeshFloat32 } from '../dev/protocol_encoder.mjs';

const near = (a, b, tol, msg) => assert.ok(Math.abs(a - b) <= tol, `${msg}: ${a} vs ${b}`);

test('BVH: single-root variant (channel-less ROOT, coils as JOINTs), lower-case channel names', () => {
  const text = `HIERARCHY
ROOT head
{
  OFFSET 1 2 3
  CHANNELS 0
  JOINT T1
  {
    OFFSET 0 0 0
    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -1 0
    }
  }
  JOINT T2
  {
    OFFSET 10 0 0
    CHANNELS 3 Xposition Yposition Zposition
    End Site{
      OFFSET 1 0 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.005
5 6 7 90 0 0 1 1 1`;
  const h = parseBvhHeader(text);
  assert.equal(h.joints.length, 3);
  assert.deepEqual(h.roots, [0]);
  assert.equal(h.channelCount, 9);
  const values = parseMotionLine(h.motionLines[0], new Float64Array(9));
  const p = evaluatePose(h, values);
  // T1: head offset (1,2,3) + its position channels (5,6,7)
  assert.deepEqual(Array.from(p.pos.subarray(3, 6)), [6, 8, 10]);
  // Zrotation 90°: End Site (0,-1,0) -> (1,0,0)
  near(p.axis[3], 1, 1e-12, 'axis x'); near(p.axis[4], 0, 1e-12, 'axis y');
  // T2: (1,2,3) + offset (10,0,0) + (1,1,1), axis = End Site (no rotation channels)
  assert.deepEqual(Array.from(p.pos.subarray(6, 9)), [12, 3, 4]);
  assert.deepEqual(Array.from(p.axis.subarray(6, 9)), [1, 0, 0]);
});

test('BVH: rotation channels compose left to right (Zrotation Xrotation Yrotation = Rz·Rx·Ry)', () => {
  const mk = (order) => parseBvhHeader(`HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 2 ${order}\nEnd Site\n{\nOFFSET 0 0 1\n}\n}\nMOTION\nFrames: 0\nFrame Time: 0.01\n`);
  // Rz(90)·Rx(90)·(0,0,1): Rx(90) takes z to -y, Rz(90) takes -y to +x
  const zx = evaluatePose(mk('Zrotation Xrotation'), Float64Array.from([90, 90]));
  near(zx.axis[0], 1, 1e-12, 'Rz·Rx x');
  // Rx(90)·Rz(90)·(0,0,1): Rz leaves z alone, Rx takes z to -y
  const xz = evaluatePose(mk('Xrotation Zrotation'), Float64Array.from([90, 90]));
  near(xz.axis[1], -1, 1e-12, 'Rx·Rz y');
});

test('BVH: errors name the line and what was expected', () => {
  const cases = [
    ['HIERARCHY\nROOT a\n{\nOFFSET 0 0 x\n}\nMOTION\nFrames: 0\nFrame Time: 0.01', 4, 'expected a number'],
    ['HIERARCHY\nROOT a\n{\nCHANNELS 1 Wrotation\n}\nMOTION\nFrames: 0\nFrame Time: 0.01', 4, "unknown channel 'Wrotation'"],
    ['HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n', 4, "no 'MOTION'"],
    ['HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: many\nFrame Time: 0.01', 7, "'Frames: N'"],
    ['HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: 0\nFrame Time: 0', 8, "'Frame Time: T'"],
    ['HIERARCHY\nJOINT a\n{\n}\nMOTION\nFrames: 0\nFrame Time: 0.01', 2, "expected 'ROOT'"],
  ];
  for (const [text, line, contains] of cases) {
    assert.throws(() => parseBvhHeader(text), (e) => e instanceof ProtocolError && e.line === line && e.message.includes(contains),
      `${contains} at line ${line}`);
  }
  const out = new Float64Array(3);
  assert.throws(() => parseMotionLine('1 2', out, 9), /2 values on a motion line, the hierarchy has 3 channels/);
  assert.throws(() => parseMotionLine('1 2 3 4', out, 9), /more than 3 values/);
  assert.throws(() => parseMotionLine('1 x2 3', out, 9), /value 2 'x2' is not a finite number/);
  assert.throws(() => parseMotionLine('1 inf 3', out, 9), /value 2 'inf' is not a finite number/);
  parseMotionLine('1 nan 3', out, 9); // a live stream's sensor without a pose
  assert.ok(Number.isNaN(out[1]) && out[2] === 3);
  assert.throws(() => new BvhStream().push('1 2 3'), /motion line before the BVH header/);
});

test('slice: a box cut at y = 0 gives its midsagittal rectangle', () => {
  // axis-aligned box x 0..10, y -2..2, z 0..4 as 12 triangles
  const v = []; for (const x of [0, 10]) for (const y of [-2, 2]) for (const z of [0, 4]) v.push(x, y, z);
  const idx = (x, y, z) => x * 4 + y * 2 + z;
  const quads = [[idx(0,0,0), idx(1,0,0), idx(1,1,0), idx(0,1,0)], [idx(0,0,1), idx(1,0,1), idx(1,1,1), idx(0,1,1)],
    [idx(0,0,0), idx(1,0,0), idx(1,0,1), idx(0,0,1)], [idx(0,1,0), idx(1,1,0), idx(1,1,1), idx(0,1,1)],
    [idx(0,0,0), idx(0,1,0), idx(0,1,1), idx(0,0,1)], [idx(1,0,0), idx(1,1,0), idx(1,1,1), idx(1,0,1)]];
  const tris = quads.flatMap(([a, b, c, d]) => [a, b, c, a, c, d]);
  const out = new Float32Array(tris.length / 3 * 4);
  const n = sliceMesh(Float32Array.from(v), Uint32Array.from(tris), out);
  assert.equal(n, 8); // two triangles per crossed face (bottom, top, front, back)
  let len = 0;
  for (let i = 0; i < n; i++) {
    const [x0, z0, x1, z1] = out.subarray(i * 4, i * 4 + 4);
    for (const [x, z] of [[x0, z0], [x1, z1]]) assert.ok((x === 0 || x === 10 || z === 0 || z === 4), `(${x}, ${z}) on the rectangle`);
    len += Math.hypot(x1 - x0, z1 - z0);
  }
  near(len, 28, 1e-5, 'perimeter');
  assert.equal(sliceMesh(Float32Array.from(v), Uint32Array.from(tris), out, 5), 0, 'plane beside the box');
});

test('contourDistance: a contour shifted by 2 mm is 2 mm away; identical contours are 0', () => {
  const a = Float32Array.from([0, 0, 10, 0, 10, 0, 20, 0]);
  const b = Float32Array.from([0, 2, 10, 2, 10, 2, 20, 2]);
  const d = contourDistance(a, 2, b, 2);
  near(d.meanMm, 2, 1e-6, 'mean'); near(d.maxMm, 2, 1e-6, 'max');
  assert.equal(contourDistance(a, 2, a, 2).maxMm, 0);
  assert.ok(Number.isNaN(contourDistance(a, 0, b, 2).meanMm));
});

test('ClockSync keeps the offset of the smallest round trip', () => {
  const c = new ClockSync(4);
  assert.equal(c.ready, false);
  // true offset: client = server + 100
  c.addSample(1000.0, 900.05, 1000.2);  // rtt 0.2, asymmetric: estimate 100.05
  c.addSample(1001.0, 901.005, 1001.01); // rtt 0.01: estimate 100.0
  c.addSample(1002.0, 902.1, 1002.3);
  near(c.offset, 100.0, 1e-9, 'offset'); near(c.rtt, 0.01, 1e-9, 'rtt');
  near(c.latency(1003.0, 902.99), 0.01, 1e-9, 'latency');
  for (let i = 0; i < 4; i++) c.addSample(2000 + i, 1900.1 + i, 2000.2 + i); // the good sample ages out
  near(c.offset, 100.0, 1e-9, 'offset after window');
  near(c.rtt, 0.2, 1e-9, 'rtt after window');
});

test('classify tells JSON, BVH and binary apart; bad JSON is a ProtocolError', () => {
  assert.equal(classify('{"type":"pong","t_client":1}').msg.type, 'pong');
  assert.equal(classify('HIERARCHY\nROOT a').kind, 'bvh');
  assert.equal(classify('1.0 2.0 3.0').kind, 'bvh');
  assert.equal(classify(new ArrayBuffer(4)).kind, 'binary');
  assert.throws(() => classify('{"type":'), ProtocolError);
  assert.throws(() => classify('{"no_type":1}'), /without a string 'type'/);
  assert.throws(() => checkHello({ protocol: 2, sensors: [] }), /protocol 2/);
  const h = checkHello({ protocol: 1, rate: 200, sensors: [{ name: 'T1' }], control: { token_required: true } });
  assert.equal(h.tokenRequired, true);
  assert.equal(h.commandsEnabled, true);
  assert.equal(checkHello({ protocol: 1, sensors: [], control: { token_required: false, enabled: false } }).commandsEnabled, false);
  assert.deepEqual(JSON.parse(subscribeMessage({ streams: ['coils', 'mesh'], rate: 60, meshEncoding: 'int16' })),
    { type: 'subscribe', streams: ['coils', 'mesh'], format: 'binary', rate: 60, mesh_encoding: 'int16' });
});

test('parseMeshTopology accepts flat or nested arrays and rejects bad indices', () => {
  const t = parseMeshTopology({ tongue: { vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles: [[0, 1, 2]] },
    jaw: { vertices: [0, 0, 0, 1, 0, 0, 0, 0, 1], triangles: [0, 1, 2] }, palate_contour: [[-10, 0, 12], [0, 0, 2]] });
  assert.equal(t.tongue.vertexCount, 3);
  assert.deepEqual(Array.from(t.jaw.triangles), [0, 1, 2]);
  assert.deepEqual(Array.from(t.palateContour), [0, 2, -10, 12]); // (x, z) pairs, anterior (larger x) first
  assert.equal(t.palate, null);
  assert.throws(() => parseMeshTopology({ tongue: { vertices: [0, 0, 0], triangles: [0, 0, 1] } }), /triangles\[2\]' = 1 is not below the vertex count 1/);
  assert.throws(() => parseMeshTopology({ jaw: {} }), /'tongue' is missing/);
});

test('MeshDecoder: a failed delta blocks further deltas until a keyframe', () => {
  const bounds = [-10, -10, -10, 10, 10, 10];
  const enc = new Int16MeshEncoder(bounds, 100);
  const meta = (seq) => ({ seq, tDevice: 0, tReceived: 0, tProcessed: 0, tSent: 0 });
  const jaw = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0];
  const a = Float32Array.from([1, 2, 3, 4, 5, 6]), b = Float32Array.from([1.5, 2, 3, 4, 5, 6.5]);
  const dec = new MeshDecoder(2);
  const positionsBefore = dec.positions;
  dec.decode(enc.encode(meta(1), a, jaw).buf);
  const d1 = enc.encode(meta(2), b, jaw);
  assert.equal(d1.delta, true);
  dec.decode(d1.buf);
  near(dec.positions[0], 1.5, 2e-4, 'delta applied');
  assert.equal(dec.positions, positionsBefore, 'no reallocation for the same vertex count');
  // corrupt a delta so it overflows, then a valid delta must be refused
  const bad = new Uint8Array(enc.encode(meta(3), a, jaw).buf.slice(0));
  new DataView(bad.buffer).setInt16(128, 32767, true);
  assert.throws(() => dec.decode(bad), /outside \[-32767, 32767\]/);
  assert.throws(() => dec.decode(enc.encode(meta(4), b, jaw).buf), /delta without a preceding int16 keyframe/);
  dec.decode(encodeMeshFloat32(meta(5), a, jaw)); // float32 is always a keyframe
  assert.equal(dec.positions[0], 1);
});

test('applyJaw applies the row-major 3x4 transform', () => {
  const jaw = Float32Array.from([0, -1, 0, 10, 1, 0, 0, 20, 0, 0, 1, 30]); // Rz(90) then t
  const out = applyJaw(jaw, Float32Array.from([1, 0, 0]), new Float32Array(3));
  assert.deepEqual(Array.from(out), [10, 21, 30]);
});

test('CoilHistory: window, order and velocity', async () => {
  const { CoilHistory } = await import('../src/state/history.js');
  const h = new CoilHistory(2, 50);
  const p = new Float32Array(6);
  for (let k = 0; k < 80; k++) { p[0] = 3 * k * 0.01; p[5] = -k; h.push(k * 0.01, p); } // x of sensor 0 moves at 3 mm/s
  assert.equal(h.length, 50);
  const T = new Float64Array(50), V = new Float64Array(50), W = new Float64Array(50);
  const n = h.series(0.2, 0, 0, T, V, W);
  assert.equal(n, 21); // samples from -0.2 s to 0 inclusive
  near(T[0], -0.2, 1e-9, 'first t'); assert.equal(T[n - 1], 0);
  for (let k = 0; k < n; k++) near(W[k], 3, 1e-3, `velocity ${k}`);
  assert.equal(h.newest(1, 2), -79);
});

test('SeqTracker counts gaps at the decimation step and treats jumps as discontinuities', async () => {
  const { SeqTracker } = await import('../src/state/history.js');
  const s = new SeqTracker();
  for (const q of [3, 6, 9, 15, 18]) s.push(q, 3, 400); // 12 missing
  assert.equal(s.gaps, 1);
  s.push(5000, 3, 400); s.push(10, 3, 400); // seek forward, then back
  assert.equal(s.discontinuities, 2);
  assert.equal(s.gaps, 1);
  // a short forward seek is a gap unless a seek was acknowledged just before
  s.push(13, 3, 400, 100); s.push(70, 3, 400, 110);
  assert.equal(s.gaps, 19);
  s.expectJump(200); s.push(73, 3, 400, 210); s.push(130, 3, 400, 220); s.push(136, 3, 400, 230);
  assert.equal(s.discontinuities, 3, 'the acknowledged seek');
  assert.equal(s.gaps, 20, 'a later gap still counts');
});

test('classifySensors: groups from roles and names, references grey, tongue coils plotted by default', async () => {
  const { classifySensors, defaultPlotSensors } = await import('../src/state/sensors.js');
  const info = classifySensors([
    { name: 'T1', role: 'tongue_tip' }, { name: 'JAW', role: 'lower_incisor' }, { name: 'UL', role: 'upper_lip' },
    { name: 'LL', role: '' }, { name: 'REF_L', role: 'reference' }, { name: 'NOSE', role: '' }, { name: 'TB', role: 'tongue_blade' },
  ], ['NOSE']);
  assert.deepEqual(info.map((s) => s.group), ['tongue', 'jaw', 'lip', 'lip', 'reference', 'reference', 'tongue']);
  assert.equal(info[2].upper, true); assert.equal(info[3].upper, false);
  assert.equal(info[4].color, '#8b949e');
  assert.deepEqual(defaultPlotSensors(info), [0, 6]);
});

test('Connection: reconnect backoff doubles from 0.25 s to 5 s and resets after a hello', async () => {
  const { Connection } = await import('../src/net/connection.js');
  const sockets = [];
  class FakeSocket { constructor(url) { this.url = url; this.readyState = 0; sockets.push(this); } close() {} send() {} }
  const saved = { ws: globalThis.WebSocket, st: globalThis.setTimeout, rnd: Math.random };
  const delays = [];
  globalThis.WebSocket = FakeSocket;
  globalThis.setTimeout = (fn, ms) => { delays.push(ms); return 0; };
  Math.random = () => 0.5; // no jitter
  try {
    const states = [];
    const c = new Connection('ws://x/', { onStateChange: (s) => states.push(s) });
    c.connect();
    for (let k = 0; k < 7; k++) sockets[sockets.length - 1].onclose({ code: 1006, reason: '' }), c.connect();
    // (no socket ever opened, so no hello timers are among these)
    assert.deepEqual(delays, [250, 500, 1000, 2000, 4000, 5000, 5000]);
    c.helloReceived();
    delays.length = 0;
    sockets[sockets.length - 1].onclose({ code: 1001, reason: 'server shutting down' });
    assert.deepEqual(delays, [250]);
    assert.ok(states.includes('reconnecting') && states.includes('connecting'));
  } finally {
    globalThis.WebSocket = saved.ws; globalThis.setTimeout = saved.st; Math.random = saved.rnd;
  }
});
