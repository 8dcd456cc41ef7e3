// The decoders against messages written by the server's own C++ encoders (protocol/messages,
// protocol/formats BVH): tests/protocol/stream_fixtures/make_stream_fixtures, run by ctest, writes
// them with manifest.json ("emalive-stream-fixtures/1") into <build>/tests/fixtures/stream/.
// Directory: $EMALIVE_STREAM_FIXTURES, else build/release/tests/fixtures/stream. Missing
// fixtures skip with a message locally and fail in CI (CI=true or EMALIVE_E2E_STRICT=1).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dirname, join, resolve } from 'node:path';
import { CoilFrame, decodeCoils, decodeCoilsJson, STATUS_NAMES } from '../src/protocol/coils_decoder.js';
import { MeshDecoder, MESH_FLAG_KEYFRAME, MESH_FLAG_DELTA } from '../src/protocol/mesh_decoder.js';
import { BvhStream, parseBvhHeader, parseMotionLine, evaluatePose, makePose } from '../src/protocol/bvh.js';
import { classify, checkHello, parseStatus } from '../src/protocol/messages.js';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const dir = process.env.EMALIVE_STREAM_FIXTURES
  ? resolve(process.env.EMALIVE_STREAM_FIXTURES) : join(ROOT, 'build', 'release', 'tests', 'fixtures', 'stream');
const strict = process.env.CI === 'true' || process.env.EMALIVE_E2E_STRICT === '1';
const manifestPath = join(dir, 'manifest.json');
const missing = !existsSync(manifestPath);
const why = `no C++ stream fixtures at ${manifestPath} (run ctest -R stream_fixtures in the build, or set EMALIVE_STREAM_FIXTURES)`;

// Cases that show a known defect of the C++ encoder (reported, not ours to fix here): node's
// `todo` runs and reports them without failing the suite; drop the entry once the encoder is fixed.

const bin = (f) => readFileSync(join(dir, f)); // a Node Buffer: often not 4-byte aligned in its pool
const aligned = (f) => { const b = bin(f); return b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength); };
const text = (f) => readFileSync(join(dir, f), 'utf8');
const near = (a, b, tol, msg) => assert.ok(Math.abs(a - b) <= tol, `${msg}: ${a} vs ${b} (tolerance ${tol})`);

function checkHeader(h, e) {
  assert.equal(String(h.seq), e.seq_text, 'seq');
  assert.equal(h.seq, e.seq);
  assert.equal(h.tDevice, e.t_device);
  assert.equal(h.tReceived, e.t_received);
  assert.equal(h.tProcessed, e.t_processed);
  assert.equal(h.tSent, e.t_sent);
}

// exact: binary float32 values compare exactly; JSON decimals within float32 rounding
function checkSensors(frame, sensors, exact) {
  assert.equal(frame.count, sensors.length);
  sensors.forEach((s, i) => {
    assert.equal(STATUS_NAMES[frame.status[i]], s.status, `sensor ${i} status`);
    for (let k = 0; k < 3; k++) {
      for (const [arr, want, what] of [[frame.pos, s.pos, 'pos'], [frame.axis, s.axis, 'axis']]) {
        const got = arr[i * 3 + k];
        if (want === null) assert.ok(Number.isNaN(got), `sensor ${i} ${what} is NaN (failed/missing), got ${got}`);
        else if (exact) assert.equal(got, want[k], `sensor ${i} ${what}[${k}]`);
        else near(got, want[k], Math.abs(want[k]) * 2 ** -23, `sensor ${i} ${what}[${k}]`);
      }
    }
    if (s.rms === null) assert.ok(Number.isNaN(frame.rms[i]), `sensor ${i} rms NaN`);
    else if (exact) assert.equal(frame.rms[i], s.rms, `sensor ${i} rms`);
    else near(frame.rms[i], s.rms, Math.abs(s.rms) * 2 ** -23, `sensor ${i} rms`);
  });
}

const CHECKS = {
  coils(c) {
    const e = c.expected[0];
    assert.equal(bin(c.files[0]).length, c.bytes);
    for (const load of [bin, aligned]) {
      const frame = new CoilFrame(2); // grows to the sensor count
      decodeCoils(load(c.files[0]), frame);
      checkHeader(frame.header, e);
      checkSensors(frame, e.sensors, true);
    }
  },
  coils_json(c) {
    const m = classify(text(c.files[0]));
    assert.equal(m.kind, 'json');
    assert.equal(m.msg.type, 'coils');
    const frame = decodeCoilsJson(m.msg, new CoilFrame(12));
    checkHeader(frame.header, c.expected[0]);
    checkSensors(frame, c.expected[0].sensors, false);
  },
  mesh(c) {
    for (const load of [bin, aligned]) {
      const dec = new MeshDecoder(0);
      c.files.forEach((f, k) => {
        const e = c.expected[k];
        dec.decode(load(f));
        checkHeader(dec.header, e);
        assert.equal(dec.header.flags, e.flags, `${f} flags`);
        assert.equal(dec.vertexCount, e.vertex_count);
        assert.deepEqual(Array.from(dec.jaw), e.jaw, `${f} jaw`);
        assert.deepEqual(Array.from(dec.bounds), e.bounds, `${f} bounds`);
        let worst = 0;
        for (let i = 0; i < e.positions.length; i++) worst = Math.max(worst, Math.abs(dec.positions[i] - e.positions[i]));
        assert.ok(worst <= c.tolerance_mm, `${f}: max difference to the C++ decoder ${worst} mm > ${c.tolerance_mm}`);
        if (e.flags & 1) {
          // int16: at most half a quantisation step (plus float32 rounding) from what was encoded
          let steps = 0;
          for (let i = 0; i < e.positions.length; i++) {
            const o = e.original_positions[i];
            if (o === null) continue; // a NaN vertex travels as the box minimum
            const a = i % 3, step = (e.bounds[a + 3] - e.bounds[a]) / 65534;
            steps = Math.max(steps, Math.abs(dec.positions[i] - o) / step);
          }
          assert.ok(steps <= 0.5 + 0.01, `${f}: ${steps} quantisation steps from the original`);
        } else {
          assert.deepEqual(Array.from(dec.positions), e.original_positions, `${f}: float32 vertices exact`);
        }
      });
      const flags = c.expected.map((e) => e.flags);
      if (flags.some((x) => x & MESH_FLAG_DELTA)) assert.ok(dec.deltas > 0 && dec.keyframes > 1, 'keyframes and deltas counted');
      assert.equal(dec.keyframes + dec.deltas, c.files.length);
      assert.equal(dec.keyframes, flags.filter((x) => x & MESH_FLAG_KEYFRAME).length);
    }
  },
  bvh(c) {
    const s = new BvhStream();
    assert.equal(s.push(text(c.files[0])), 'header');
    assert.equal(s.header.frames, 0);
    const poses = text(c.files[1]).split('\n').filter(Boolean).map((line) => {
      assert.ok(!line.startsWith('{'), 'a BVH message never starts with {');
      assert.equal(classify(line).kind, 'bvh');
      assert.equal(s.push(line), 'frame');
      return { pos: Array.from(s.pose.pos), axis: Array.from(s.pose.axis) };
    });
    checkBvh(c, s.header, poses);
  },
  bvh_file(c) {
    const header = parseBvhHeader(text(c.files[0]));
    assert.equal(header.frames, header.motionLines.length);
    const values = new Float64Array(header.channelCount);
    const poses = header.motionLines.map((l, k) => {
      const p = evaluatePose(header, parseMotionLine(l, values, header.motionFirstLine + k), makePose(header));
      return { pos: Array.from(p.pos), axis: Array.from(p.axis) };
    });
    checkBvh(c, header, poses);
  },
  server_json(c) {
    const m = classify(text(c.files[0]));
    assert.equal(m.kind, 'json');
    const e = c.expected;
    assert.equal(m.msg.type, e.type);
    if (e.type === 'hello') assert.deepEqual(checkHello(m.msg), { ...e.hello, coordinates: 'head' });
    else if (e.type === 'status') assert.deepEqual(parseStatus(m.msg), e.status);
    else for (const [k, v] of Object.entries(e)) assert.deepEqual(m.msg[k], v, k);
  },
};

function checkBvh(c, header, poses) {
  near(header.frameTime, c.frame_time, 1e-9 * c.frame_time, 'Frame Time');
  assert.equal(header.roots.length, c.roots, 'ROOT count');
  assert.equal(poses.length, c.expected.length);
  const names = header.joints.map((j) => j.name);
  c.expected.forEach((e, k) => e.sensors.forEach((s) => {
    const j = names.indexOf(s.name);
    assert.ok(j >= 0, `joint ${s.name} in the hierarchy`);
    for (let a = 0; a < 3; a++) {
      const p = poses[k].pos[j * 3 + a], ax = poses[k].axis[j * 3 + a];
      if (s.pos === null) { assert.ok(Number.isNaN(p) && Number.isNaN(ax), `frame ${k} ${s.name}: NaN for a failed sensor`); continue; }
      near(p, s.pos[a], c.tolerance_mm, `frame ${k} ${s.name} pos[${a}]`);
      near(ax, s.axis[a], c.tolerance_axis, `frame ${k} ${s.name} axis[${a}]`);
    }
  }));
}

if (missing) {
  test('C++ stream fixtures are present', { skip: strict ? false : why }, () => assert.fail(why));
} else {
  const manifest = JSON.parse(readFileSync(manifestPath, 'utf8'));
  test('manifest format and coverage', () => {
    assert.equal(manifest.format, 'emalive-stream-fixtures/1');
    const types = new Set(manifest.cases.map((c) => c.type));
    for (const t of ['coils', 'coils_json', 'mesh', 'bvh', 'bvh_file', 'server_json']) assert.ok(types.has(t), `no ${t} case`);
  });
  for (const c of manifest.cases) test(`C++ fixture ${c.name} (${c.type})`, () => CHECKS[c.type](c));
}
