// The 48-byte header that starts every binary server message (docs/protocol.md, "binary").
// Little-endian throughout. No DOM dependency: runs in Node's test runner and in the browser.
import { ProtocolError } from './errors.js';

export const HEADER_BYTES = 48;
export const KIND_COILS = 1;
export const KIND_MESH = 2;
export const KIND_TEMPLATE_MESH = 3; // the template tongue (docs/biofeedback.md): the kind-2 payload, float32 keyframes only
export const PROTOCOL_BINARY_VERSION = 1;

// Reads the header into `out` (reused by the caller to avoid allocation) and checks that the
// payload length agrees with the message length. Returns `out`.
export function readHeader(view, out = {}) {
  if (view.byteLength < HEADER_BYTES) {
    throw new ProtocolError(`message of ${view.byteLength} bytes is shorter than the ${HEADER_BYTES}-byte header`,
      { offset: 0, what: 'binary header' });
  }
  const kind = view.getUint8(0);
  const version = view.getUint8(1);
  if (kind !== KIND_COILS && kind !== KIND_MESH && kind !== KIND_TEMPLATE_MESH) {
    throw new ProtocolError(`kind ${kind} is unknown (expected 1 = coils, 2 = mesh or 3 = template mesh)`, { offset: 0, what: 'binary header' });
  }
  if (version !== PROTOCOL_BINARY_VERSION) {
    throw new ProtocolError(`version ${version} is not supported (expected 1)`, { offset: 1, what: 'binary header' });
  }
  const payload = view.getUint32(4, true);
  if (payload !== view.byteLength - HEADER_BYTES) {
    throw new ProtocolError(`payload length ${payload} disagrees with the message (${view.byteLength - HEADER_BYTES} bytes after the header)`,
      { offset: 4, what: 'binary header' });
  }
  out.kind = kind;
  out.version = version;
  out.flags = view.getUint16(2, true);
  out.payloadBytes = payload;
  // seq is a u64; Number is exact up to 2^53 (≈ 1.4 million years at 200 Hz).
  const lo = view.getUint32(8, true);
  const hi = view.getUint32(12, true);
  out.seq = hi * 4294967296 + lo;
  out.tDevice = view.getFloat64(16, true);
  out.tReceived = view.getFloat64(24, true);
  out.tProcessed = view.getFloat64(32, true);
  out.tSent = view.getFloat64(40, true);
  return out;
}

// Accepts an ArrayBuffer, a typed array or a Node Buffer and returns a DataView over exactly
// the message bytes.
export function asDataView(data) {
  if (data instanceof DataView) return data;
  if (data instanceof ArrayBuffer) return new DataView(data);
  if (ArrayBuffer.isView(data)) return new DataView(data.buffer, data.byteOffset, data.byteLength);
  throw new ProtocolError('expected binary data (ArrayBuffer or typed array)');
}

export const littleEndianHost = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
