// Decodes kind-1 `coils` binary messages into preallocated typed arrays
// (docs/protocol.md "kind 1, coils"): u16 N, u16 reserved, then N records of 32 bytes.
import { ProtocolError } from './errors.js';
import { HEADER_BYTES, KIND_COILS, readHeader, asDataView } from './binary_header.js';

export const COIL_RECORD_BYTES = 32;
export const STATUS_NAMES = ['ok', 'recovered', 'failed', 'missing'];
export const STATUS_CODES = { ok: 0, recovered: 1, failed: 2, missing: 3 };

// One frame of coil poses. Arrays are sized once for `capacity` sensors and reused: decoding
// a frame allocates nothing unless the sensor count grows.
export class CoilFrame {
  constructor(capacity = 16) {
    this.header = { kind: 0, version: 0, flags: 0, payloadBytes: 0, seq: 0, tDevice: 0, tReceived: 0, tProcessed: 0, tSent: 0 };
    this.count = 0;
    this.allocate(capacity);
  }
  allocate(capacity) {
    this.capacity = capacity;
    this.pos = new Float32Array(capacity * 3);
    this.axis = new Float32Array(capacity * 3);
    this.rms = new Float32Array(capacity);
    this.status = new Uint8Array(capacity);
  }
  copyFrom(other) {
    if (this.capacity < other.count) this.allocate(other.count);
    Object.assign(this.header, other.header);
    this.count = other.count;
    this.pos.set(other.pos.subarray(0, other.count * 3));
    this.axis.set(other.axis.subarray(0, other.count * 3));
    this.rms.set(other.rms.subarray(0, other.count));
    this.status.set(other.status.subarray(0, other.count));
    return this;
  }
}

// Fills `frame` from one binary message. Throws ProtocolError on any inconsistency.
export function decodeCoils(data, frame) {
  const view = asDataView(data);
  const h = readHeader(view, frame.header);
  if (h.kind !== KIND_COILS) throw new ProtocolError(`kind ${h.kind} is not coils (1)`, { offset: 0, what: 'coils' });
  if (h.payloadBytes < 4) throw new ProtocolError('payload too short for the sensor count', { offset: HEADER_BYTES, what: 'coils' });
  const n = view.getUint16(HEADER_BYTES, true);
  const expected = 4 + n * COIL_RECORD_BYTES;
  if (h.payloadBytes !== expected) {
    throw new ProtocolError(`${n} sensors need a payload of ${expected} bytes, got ${h.payloadBytes}`, { offset: HEADER_BYTES, what: 'coils' });
  }
  if (frame.capacity < n) frame.allocate(n);
  frame.count = n;
  const { pos, axis, rms, status } = frame;
  let o = HEADER_BYTES + 4;
  for (let i = 0; i < n; i++, o += COIL_RECORD_BYTES) {
    const i3 = i * 3;
    pos[i3] = view.getFloat32(o, true);
    pos[i3 + 1] = view.getFloat32(o + 4, true);
    pos[i3 + 2] = view.getFloat32(o + 8, true);
    axis[i3] = view.getFloat32(o + 12, true);
    axis[i3 + 1] = view.getFloat32(o + 16, true);
    axis[i3 + 2] = view.getFloat32(o + 20, true);
    rms[i] = view.getFloat32(o + 24, true);
    const s = view.getUint8(o + 28);
    if (s > 3) throw new ProtocolError(`sensor ${i} status ${s} is not 0..3`, { offset: o + 28, what: 'coils' });
    status[i] = s;
  }
  return frame;
}

// Fills `frame` from a JSON `coils` message (already parsed). Same output as decodeCoils, so
// the rest of the viewer does not care which format was subscribed. null pos/axis become NaN.
export function decodeCoilsJson(msg, frame) {
  if (!Array.isArray(msg.sensors)) throw new ProtocolError("'sensors' must be an array", { what: 'coils json' });
  const n = msg.sensors.length;
  if (frame.capacity < n) frame.allocate(n);
  frame.count = n;
  const h = frame.header;
  h.kind = KIND_COILS; h.version = 1; h.flags = 0; h.payloadBytes = 0;
  h.seq = num(msg.seq, 'seq');
  h.tDevice = num(msg.t_device, 't_device');
  h.tReceived = num(msg.t_received, 't_received');
  h.tProcessed = msg.t_processed === undefined ? NaN : num(msg.t_processed, 't_processed');
  h.tSent = msg.t_sent === undefined ? NaN : num(msg.t_sent, 't_sent');
  for (let i = 0; i < n; i++) {
    const s = msg.sensors[i];
    const code = STATUS_CODES[s.status];
    if (code === undefined) throw new ProtocolError(`sensors[${i}].status '${s.status}' is not ok/recovered/failed/missing`, { what: 'coils json' });
    frame.status[i] = code;
    fill3(frame.pos, i, s.pos, `sensors[${i}].pos`);
    fill3(frame.axis, i, s.axis, `sensors[${i}].axis`);
    frame.rms[i] = s.rms === null || s.rms === undefined ? NaN : num(s.rms, `sensors[${i}].rms`);
  }
  return frame;
}

function num(v, name) {
  if (typeof v !== 'number') throw new ProtocolError(`'${name}' must be a number`, { what: 'coils json' });
  return v;
}

function fill3(out, i, v, name) {
  if (v === null || v === undefined) { out[i * 3] = out[i * 3 + 1] = out[i * 3 + 2] = NaN; return; }
  if (!Array.isArray(v) || v.length !== 3) throw new ProtocolError(`'${name}' must be [x, y, z] or null`, { what: 'coils json' });
  out[i * 3] = num(v[0], name); out[i * 3 + 1] = num(v[1], name); out[i * 3 + 2] = num(v[2], name);
}
