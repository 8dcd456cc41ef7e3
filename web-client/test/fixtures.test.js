// Decoders against the fixture frames described by fixtures/manifest.json (docs/viewer.md).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dirname, join } from 'node:path';
import { CoilFrame, decodeCoils, decodeCoilsJson, STATUS_NAMES } from '../src/protocol/coils_decoder.js';
import { MeshDecoder } from '../src/protocol/mesh_decoder.js';
import { BvhStream, parseBvhHeader, parseMotionLine, evaluatePose, makePose } from '../src/protocol/bvh.js';
import { ProtocolError } from '../src/protocol/errors.js';

const dir = join(dirname(fileURLToPath(import.meta.url)), 'fixtures');
const manifest = JSON.parse(readFileSync(join(dir, 'manifest.json'), 'utf8'));
const bin = (f) => readFileSync(join(dir, f)); // a Node Buffer: often not 4-byte aligned in its pool
const aligned = (f) => { const b = bin(f); return b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength); };

function checkHeader(h, e) {
  assert.equal(h.seq, e.seq);
  assert.equal(h.tDevice, e.t_device);
  assert.equal(h.tReceived, e.t_received);
  assert.equal(h.tProcessed, e.t_processed);
  assert.equal(h.tSent, e.t_sent);
}

function checkCoils(frame, e) {
  checkHeader(frame.header, e);
  assert.equal(frame.count, e.sensors.length);
  e.sensors.forEach((s, i) => {
    assert.equal(STATUS_NAMES[frame.status[i]], s.status, `sensor ${i} status`);
    for (let k = 0; k < 3; k++) {
      if (s.pos === null) { assert.ok(Number.isNaN(frame.pos[i * 3 + k])); assert.ok(Number.isNaN(frame.axis[i * 3 + k])); }
      else { assert.equal(frame.pos[i * 3 + k], s.pos[k]); assert.equal(frame.axis[i * 3 + k], s.axis[k]); }
    }
    assert.equal(frame.rms[i], s.rms);
  });
}

for (const c of manifest.cases) {
  test(`fixture ${c.name} (${c.type})`, () => {
    if (c.type === 'coils') {
      for (const load of [bin, aligned]) {
        const frame = new CoilFrame(4); // grows to the sensor count
        decodeCoils(load(c.files[0]), frame);
        checkCoils(frame, c.expected[0]);
      }
    } else if (c.type === 'coils_json') {
      const frame = decodeCoilsJson(JSON.parse(readFileSync(join(dir, c.files[0]), 'utf8')), new CoilFrame(12));
      const e = c.expected[0];
      checkHeader(frame.header, e);
      e.sensors.forEach((s, i) => {
        assert.equal(STATUS_NAMES[frame.status[i]], s.status);
        if (s.pos) for (let k = 0; k < 3; k++) assert.ok(Math.abs(frame.pos[i * 3 + k] - s.pos[k]) < 1e-5);
        else assert.ok(Number.isNaN(frame.pos[i * 3]));
      });
    } else if (c.type === 'mesh') {
      for (const load of [bin, aligned]) {
        const dec = new MeshDecoder(0);
        c.files.forEach((f, k) => {
          const e = c.expected[k];
          dec.decode(load(f));
          checkHeader(dec.header, e);
          assert.equal(dec.header.flags, e.flags, `${f} flags`);
          assert.equal(dec.vertexCount, e.vertex_count);
          assert.deepEqual(Array.from(dec.jaw), e.jaw);
          let worst = 0, worstOriginal = 0;
          for (let i = 0; i < e.positions.length; i++) worst = Math.max(worst, Math.abs(dec.positions[i] - e.positions[i]));
          assert.ok(worst <= c.tolerance_mm, `${f}: max error ${worst} mm > ${c.tolerance_mm}`);
          if (e.original_positions) {
            // quantisation error is at most half a step per axis (+ float32 rounding)
            for (let i = 0; i < e.positions.length; i++) {
              const a = i % 3, step = (e.bounds[a + 3] - e.bounds[a]) / 65534;
              worstOriginal = Math.max(worstOriginal, Math.abs(dec.positions[i] - e.original_positions[i]) / step);
            }
            assert.ok(worstOriginal <= 0.5 + 0.01, `${f}: ${worstOriginal} quantisation steps from the original`);
          }
        });
      }
    } else if (c.type === 'error') {
      const decode = c.decoder === 'coils' ? (d) => decodeCoils(d, new CoilFrame(12)) : (d) => new MeshDecoder(0).decode(d);
      assert.throws(() => decode(bin(c.files[0])), (err) => {
        assert.ok(err instanceof ProtocolError, `not a ProtocolError: ${err}`);
        assert.equal(err.offset, c.error.offset, err.message);
        assert.ok(err.message.includes(c.error.contains), err.message);
        return true;
      });
    } else if (c.type === 'bvh' || c.type === 'bvh_file') {
      let poses = [];
      let header;
      if (c.type === 'bvh') {
        const s = new BvhStream();
        assert.equal(s.push(readFileSync(join(dir, c.files[0]), 'utf8')), 'header');
        header = s.header;
        assert.equal(header.frames, 0);
        for (const line of readFileSync(join(dir, c.files[1]), 'utf8').split('\n').filter(Boolean)) {
          assert.equal(s.push(line), 'frame');
          poses.push({ pos: Array.from(s.pose.pos), axis: Array.from(s.pose.axis) });
        }
      } else {
        header = parseBvhHeader(readFileSync(join(dir, c.files[0]), 'utf8'));
        assert.equal(header.frames, header.motionLines.length);
        const values = new Float64Array(header.channelCount);
        poses = header.motionLines.map((l, k) => {
          const p = evaluatePose(header, parseMotionLine(l, values, header.motionFirstLine + k), makePose(header));
          return { pos: Array.from(p.pos), axis: Array.from(p.axis) };
        });
      }
      assert.ok(Math.abs(header.frameTime - c.frame_time) < 1e-6);
      assert.equal(header.roots.length, c.expected[0].sensors.length, 'one ROOT per sensor');
      assert.equal(poses.length, c.expected.length);
      c.expected.forEach((e, k) => e.sensors.forEach((s, i) => {
        assert.equal(header.joints[i].name, s.name);
        for (let a = 0; a < 3; a++) {
          assert.ok(Math.abs(poses[k].pos[i * 3 + a] - s.pos[a]) <= c.tolerance_mm, `frame ${k} ${s.name} pos`);
          assert.ok(Math.abs(poses[k].axis[i * 3 + a] - s.axis[a]) <= c.tolerance_axis, `frame ${k} ${s.name} axis ${poses[k].axis[i * 3 + a]} vs ${s.axis[a]}`);
        }
      }));
    } else {
      assert.fail(`unknown fixture type ${c.type}`);
    }
  });
}
