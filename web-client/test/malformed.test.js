// Malformed binary messages: each must throw a ProtocolError naming the byte offset and what was
// expected (docs/viewer.md). Built in memory by mutating well-formed messages of the JavaScript
// encoder (dev/protocol_encoder.mjs, written from protocol.md); the well-formed messages of the
// real C++ encoders are checked in stream_fixtures.test.js.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { CoilFrame, decodeCoils } from '../src/protocol/coils_decoder.js';
import { MeshDecoder } from '../src/protocol/mesh_decoder.js';
import { ProtocolError } from '../src/protocol/errors.js';
import * as enc from '../dev/protocol_encoder.mjs';

const meta = (seq) => ({ seq, tDevice: seq * 0.005, tReceived: 1765640000 + seq * 0.005, tProcessed: 1765640000.0002, tSent: 1765640000.0003 });
const sensors = Array.from({ length: 12 }, (_, i) => ({ pos: [i, -i, 2 * i], axis: [0, 0, 1], rms: 1 + i, status: 'ok' }));
const V = 40;
const verts = (k) => Float64Array.from({ length: V * 3 }, (_, i) => -30 + (i % 17) + 0.5 * Math.sin(k + i));
const jaw = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0];
const good = () => new Uint8Array(enc.encodeCoils(meta(1), sensors));

const cases = [
  ['truncated header', 'coils', () => good().slice(0, 20), 0, 'shorter than'],
  ['payload length', 'coils', () => { const g = good(); return g.slice(0, g.length - 4); }, 4, 'payload length'],
  ['unknown kind', 'coils', () => { const b = good(); b[0] = 9; return b; }, 0, 'kind 9'],
  ['unknown version', 'coils', () => { const b = good(); b[1] = 2; return b; }, 1, 'version 2'],
  ['status byte', 'coils', () => { const b = good(); b[52 + 28] = 7; return b; }, 80, 'status 7'],
  ['sensor count', 'coils', () => { const b = good(); new DataView(b.buffer).setUint16(48, 13, true); return b; }, 48, '13 sensors'],
  ['mesh kind sent to the coils decoder', 'coils', () => new Uint8Array(enc.encodeMeshFloat32(meta(3), verts(0), jaw)), 0, 'not coils'],
  ['delta first', 'mesh', () => {
    const e = new enc.Int16MeshEncoder([-65, -12, -32, 5, 12, -5], 30);
    e.encode(meta(1), verts(0), jaw);
    return new Uint8Array(e.encode(meta(2), verts(1), jaw).buf);
  }, 2, 'delta without'],
  ['mesh vertex count', 'mesh', () => {
    const b = new Uint8Array(enc.encodeMeshFloat32(meta(3), verts(0), jaw));
    new DataView(b.buffer).setUint32(48, V + 1, true); return b;
  }, 48, `${V + 1} float32 vertices`],
  ['mesh flags', 'mesh', () => {
    const b = new Uint8Array(enc.encodeMeshFloat32(meta(3), verts(0), jaw));
    new DataView(b.buffer).setUint16(2, 6, true); return b;
  }, 2, 'delta flag set on a float32'],
  ['int16 keyframe value -32768', 'mesh', () => {
    const e = new enc.Int16MeshEncoder([-65, -12, -32, 5, 12, -5], 30);
    const b = new Uint8Array(e.encode(meta(1), verts(0), jaw).buf);
    new DataView(b.buffer).setInt16(128 + 2 * 5, -32768, true); return b;
  }, 128 + 2 * 5, 'below -32767'],
];

for (const [name, decoder, bytes, offset, contains] of cases) {
  test(`malformed: ${name} → ProtocolError at byte ${offset}`, () => {
    const decode = decoder === 'coils' ? (d) => decodeCoils(d, new CoilFrame(12)) : (d) => new MeshDecoder(0).decode(d);
    assert.throws(() => decode(bytes()), (err) => {
      assert.ok(err instanceof ProtocolError, `not a ProtocolError: ${err}`);
      assert.equal(err.offset, offset, err.message);
      assert.ok(err.message.includes(contains), err.message);
      return true;
    });
  });
}
