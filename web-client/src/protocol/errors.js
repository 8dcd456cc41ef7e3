// The one error type of every decoder in this folder. A decoder never returns garbage:
// it either fills its output completely or throws a ProtocolError that says what was expected
// and where (byte offset for binary messages, line number for BVH text).
export class ProtocolError extends Error {
  constructor(message, { offset = null, line = null, what = 'message' } = {}) {
    const where = offset !== null ? ` at byte ${offset}` : line !== null ? ` at line ${line}` : '';
    super(`${what}${where}: ${message}`);
    this.name = 'ProtocolError';
    this.offset = offset;
    this.line = line;
  }
}
