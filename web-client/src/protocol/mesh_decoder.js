// Decodes kind-2 `mesh` binary messages (docs/protocol.md "kind 2, mesh") into preallocated
// typed arrays: float32 keyframes, int16 quantised keyframes and int16 deltas against the
// previous quantised values. The decoder is stateful (deltas need the previous frame); after
// any error it refuses deltas until the next keyframe, so a lost or bad message can never leave
// the tongue silently wrong. `new MeshDecoder(0, { kind: KIND_TEMPLATE_MESH })` decodes the
// template tongue's kind-3 messages instead: the same payload, float32 keyframes only.
import { ProtocolError } from './errors.js';
import { HEADER_BYTES, KIND_MESH, KIND_TEMPLATE_MESH, readHeader, asDataView, littleEndianHost } from './binary_header.js';

export const MESH_FLAG_INT16 = 1;
export const MESH_FLAG_KEYFRAME = 2;
export const MESH_FLAG_DELTA = 4;
export const MESH_FIXED_BYTES = 80; // V, reserved, jaw 3x4, bounds 6 (all before the vertices)
const Q_MAX = 32767;
const Q_SPAN = 65534;

export class MeshDecoder {
  constructor(vertexCount = 0, { kind = KIND_MESH } = {}) {
    this.kind = kind;
    this.header = { kind: 0, version: 0, flags: 0, payloadBytes: 0, seq: 0, tDevice: 0, tReceived: 0, tProcessed: 0, tSent: 0 };
    this.jaw = new Float32Array(12);     // row-major 3x4 [R | t], mm
    this.bounds = new Float32Array(6);   // min xyz, max xyz (zeros for float32)
    this.vertexCount = 0;
    this.haveQuantised = false;          // a valid int16 keyframe (and its deltas) has been seen
    this.keyframes = 0;
    this.deltas = 0;
    this.resize(vertexCount);
  }

  // Allocation happens here only: at construction and when the server's vertex count changes.
  resize(vertexCount) {
    if (vertexCount === this.vertexCount && this.positions) return;
    this.vertexCount = vertexCount;
    this.positions = new Float32Array(vertexCount * 3); // decoded tongue vertices, mm, head frame
    this.quantised = new Int16Array(vertexCount * 3);   // last int16 values (for deltas)
    this.haveQuantised = false;
  }

  // Decodes one message into this.positions / this.jaw / this.header. Returns this.
  decode(data) {
    const view = asDataView(data);
    const h = readHeader(view, this.header);
    const template = this.kind === KIND_TEMPLATE_MESH;
    const what = template ? 'template mesh' : 'mesh';
    if (h.kind !== this.kind) throw new ProtocolError(`kind ${h.kind} is not ${what} (${this.kind})`, { offset: 0, what });
    if (h.payloadBytes < MESH_FIXED_BYTES) {
      throw new ProtocolError(`payload of ${h.payloadBytes} bytes is shorter than the ${MESH_FIXED_BYTES} fixed bytes`, { offset: HEADER_BYTES, what });
    }
    const int16 = (h.flags & MESH_FLAG_INT16) !== 0;
    const keyframe = (h.flags & MESH_FLAG_KEYFRAME) !== 0;
    const delta = (h.flags & MESH_FLAG_DELTA) !== 0;
    if (h.flags & ~7) throw new ProtocolError(`unknown flag bits 0x${(h.flags & ~7).toString(16)}`, { offset: 2, what });
    if (delta && !int16) throw new ProtocolError('delta flag set on a float32 mesh', { offset: 2, what });
    if (int16 && keyframe === delta) throw new ProtocolError('an int16 mesh must be either a keyframe or a delta', { offset: 2, what });
    if (template && (int16 || !keyframe)) throw new ProtocolError(`flags 0x${h.flags.toString(16)}: a template mesh is a float32 keyframe (flags 0x2)`, { offset: 2, what });

    const p = HEADER_BYTES;
    const v = view.getUint32(p, true);
    const bytesPerValue = int16 ? 2 : 4;
    const expected = MESH_FIXED_BYTES + v * 3 * bytesPerValue;
    if (h.payloadBytes !== expected) {
      throw new ProtocolError(`${v} ${int16 ? 'int16' : 'float32'} vertices need a payload of ${expected} bytes, got ${h.payloadBytes}`,
        { offset: p, what });
    }
    if (delta && (!this.haveQuantised || v !== this.vertexCount)) {
      this.haveQuantised = false;
      throw new ProtocolError('delta without a preceding int16 keyframe of the same vertex count', { offset: 2, what });
    }
    this.resize(v);
    for (let i = 0; i < 12; i++) this.jaw[i] = view.getFloat32(p + 8 + 4 * i, true);
    for (let i = 0; i < 6; i++) this.bounds[i] = view.getFloat32(p + 56 + 4 * i, true);

    const vo = p + MESH_FIXED_BYTES; // 128: aligned for both f32 and i16 views
    const n = v * 3;
    const aligned = littleEndianHost && (view.byteOffset + vo) % 4 === 0;
    if (!int16) {
      if (aligned) this.positions.set(new Float32Array(view.buffer, view.byteOffset + vo, n));
      else for (let i = 0; i < n; i++) this.positions[i] = view.getFloat32(vo + 4 * i, true);
      this.haveQuantised = false;
      this.keyframes++;
      return this;
    }

    // int16: one fused pass per vertex (copy or accumulate, range check, dequantise)
    const q = this.quantised, pos = this.positions, bd = this.bounds;
    const lo0 = bd[0], lo1 = bd[1], lo2 = bd[2];
    const k0 = (bd[3] - lo0) / Q_SPAN, k1 = (bd[4] - lo1) / Q_SPAN, k2 = (bd[5] - lo2) / Q_SPAN;
    const c0 = lo0 + Q_MAX * k0, c1 = lo1 + Q_MAX * k1, c2 = lo2 + Q_MAX * k2; // value = c + q·k
    const src = aligned ? new Int16Array(view.buffer, view.byteOffset + vo, n) : readInt16(view, vo, n);
    let bad = -1;
    if (keyframe) {
      for (let i = 0; i < n; i += 3) {
        const x = src[i], y = src[i + 1], z = src[i + 2];
        if (x < -Q_MAX || y < -Q_MAX || z < -Q_MAX) { bad = i; break; }
        q[i] = x; q[i + 1] = y; q[i + 2] = z;
        pos[i] = c0 + x * k0; pos[i + 1] = c1 + y * k1; pos[i + 2] = c2 + z * k2;
      }
    } else {
      for (let i = 0; i < n; i += 3) {
        const x = q[i] + src[i], y = q[i + 1] + src[i + 1], z = q[i + 2] + src[i + 2];
        if (x > Q_MAX || x < -Q_MAX || y > Q_MAX || y < -Q_MAX || z > Q_MAX || z < -Q_MAX) { bad = i; break; }
        q[i] = x; q[i + 1] = y; q[i + 2] = z;
        pos[i] = c0 + x * k0; pos[i + 1] = c1 + y * k1; pos[i + 2] = c2 + z * k2;
      }
    }
    if (bad >= 0) {
      this.haveQuantised = false; // positions are partly updated: refuse deltas until a keyframe
      let j = bad;
      for (; j < bad + 3; j++) { const v = keyframe ? src[j] : q[j] + src[j]; if (v > Q_MAX || v < -Q_MAX) break; }
      const v = keyframe ? src[j] : q[j] + src[j];
      throw new ProtocolError(keyframe ? `value ${v} is below -32767` : `delta takes value ${j} to ${v}, outside [-32767, 32767]`,
        { offset: vo + 2 * j, what });
    }
    if (keyframe) this.keyframes++; else this.deltas++;
    this.haveQuantised = true;
    return this;
  }
}

function readInt16(view, offset, n) {
  const out = new Int16Array(n);
  for (let i = 0; i < n; i++) out[i] = view.getInt16(offset + 2 * i, true);
  return out;
}

// Applies the row-major 3x4 jaw transform to rest vertices (flat xyz), writing into `out`.
export function applyJaw(jaw, rest, out) {
  const n = rest.length;
  for (let i = 0; i < n; i += 3) {
    const x = rest[i], y = rest[i + 1], z = rest[i + 2];
    out[i] = jaw[0] * x + jaw[1] * y + jaw[2] * z + jaw[3];
    out[i + 1] = jaw[4] * x + jaw[5] * y + jaw[6] * z + jaw[7];
    out[i + 2] = jaw[8] * x + jaw[9] * y + jaw[10] * z + jaw[11];
  }
  return out;
}
