// The midsagittal palate and jaw contours: the live `palate` message, /api/mesh's palate_contour
// order, the status normalisation, and the open oral boundary of a closed mesh cut.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { classify, parsePalateMessage, parseMeshTopology, parseStatus } from '../src/protocol/messages.js';
import { sliceMesh, cutBoundary } from '../src/geom/slice.js';
import { ProtocolError } from '../src/protocol/errors.js';

test('palate message: points_mm become midsagittal (x, z) pairs, anterior first', () => {
  const text = JSON.stringify({ type: 'palate', source: 'live', points_mm: [[-40, 0.5, 12], [-20, 0, 15], [-5, -0.2, 8]], samples: 240 });
  const m = classify(text);
  assert.equal(m.kind, 'json'); assert.equal(m.msg.type, 'palate');
  const p = parsePalateMessage(m.msg);
  assert.equal(p.source, 'live'); assert.equal(p.samples, 240);
  assert.deepEqual(Array.from(p.contour), [-5, 8, -20, 15, -40, 12]); // reversed: x falls posteriorly
  assert.throws(() => parsePalateMessage({ type: 'palate', points_mm: [[1, 2]] }), (e) => e instanceof ProtocolError && /points_mm\[0\]/.test(e.message));
  assert.throws(() => parsePalateMessage({ type: 'palate' }), ProtocolError);
  assert.throws(() => parsePalateMessage({ type: 'palate', points_mm: [[1, 2, null]] }), ProtocolError);
});

test('palate_contour of /api/mesh: [[x,y,z]] to (x, z), anterior first', () => {
  const t = parseMeshTopology({ tongue: { vertices: [0, 0, 0], triangles: [] }, palate_contour: [[-30, 0, 10], [-2, 0, 4]] });
  assert.deepEqual(Array.from(t.palateContour), [-2, 4, -30, 10]);
  assert.equal(parseMeshTopology({ tongue: { vertices: [0, 0, 0], triangles: [] }, palate_contour: [] }).palateContour, null);
});

test('status: normalised fields, defaults when parts are missing', () => {
  const s = parseStatus({ type: 'status', source: { state: 'stalled', kind: 'serial' } });
  assert.equal(s.sourceState, 'stalled'); assert.equal(s.replay, null); assert.equal(s.recording.active, false);
  assert.equal(s.clientSkipped, 0);
});

// A closed "maxilla" section: a box from x = -50 to 0 between z = 5 (oral) and z = 20 (nasal),
// with an incisor hanging down to z = -8 at x in [-8, 0] — as a closed polygon of segments.
function polygonSegs(pts) {
  const out = new Float32Array(pts.length * 4);
  for (let i = 0; i < pts.length; i++) {
    const [ax, az] = pts[i], [bx, bz] = pts[(i + 1) % pts.length];
    out.set([ax, az, bx, bz], i * 4);
  }
  return { segs: out, n: pts.length };
}

test('cutBoundary: the oral side of a closed maxilla cut, open, from the incisal tip backwards', () => {
  const { segs, n } = polygonSegs([[-50, 5], [-8, 5], [-6, -8], [2, -8], [4, 20], [-50, 20]]);
  const b = cutBoundary(segs, n, -1, 0.5);
  const k = b.length / 2;
  assert.ok(k > 50, `${k} points`);
  // starts at the incisal edge, ends at the posterior end, x falls monotonically
  assert.ok(b[1] === -8 && b[0] <= 2 && b[0] >= -6, `starts at (${b[0]}, ${b[1]})`);
  assert.equal(b[2 * (k - 1)], -50);
  for (let i = 1; i < k; i++) assert.ok(b[2 * i] < b[2 * (i - 1)], 'x decreases');
  // never the nasal side: every z is at most the oral surface (5) or the tooth
  for (let i = 0; i < k; i++) assert.ok(b[2 * i + 1] <= 5 + 1e-6, `z ${b[2 * i + 1]} at x ${b[2 * i]}`);
  // the vault part lies on z = 5
  const at = (x) => { for (let i = 0; i < k; i++) if (Math.abs(b[2 * i] - x) < 0.26) return b[2 * i + 1]; return NaN; };
  assert.equal(at(-30), 5);
  assert.ok(at(-7) < 5 && at(-7) > -8, 'the lingual face of the incisor rises between the tip and the vault');
});

test('cutBoundary: the upper side of a mandible cut for the jaw', () => {
  const { segs, n } = polygonSegs([[-20, -40], [-2, -40], [2, -25], [-1, -10], [-4, -10], [-20, -30]]);
  const b = cutBoundary(segs, n, +1, 0.5);
  assert.ok(b[1] === -10, `starts at the lower incisal edge, z ${b[1]}`);
  assert.equal(b[b.length - 2], -20);
  assert.ok(b[b.length - 1] <= -30 + 1e-6 && b[b.length - 1] >= -30 - 1e-6);
});

test('cutBoundary on a real slice and on nothing', () => {
  assert.equal(cutBoundary(new Float32Array(0), 0, -1).length, 0);
  // a tetrahedron straddling y = 0
  const v = Float32Array.from([0, -1, 0, 10, -1, 0, 5, 1, 0, 5, 0.5, 8]);
  const tri = Uint32Array.from([0, 1, 2, 0, 1, 3, 1, 2, 3, 0, 2, 3]);
  const segs = new Float32Array(16);
  const ns = sliceMesh(v, tri, segs);
  const b = cutBoundary(segs, ns, -1, 0.25);
  assert.ok(b.length >= 4);
  for (let i = 0; i < b.length; i += 2) assert.ok(Number.isFinite(b[i]) && Number.isFinite(b[i + 1]));
});
