// Ring buffer of recent coil positions for the time-series plots. DOM-free.
// Stores, per received frame, the device time and every sensor's xyz (NaN when failed).
export class CoilHistory {
  constructor(sensorCount, capacity) {
    this.sensorCount = sensorCount;
    this.capacity = capacity;
    this.t = new Float64Array(capacity);
    this.pos = new Float32Array(capacity * sensorCount * 3);
    this.start = 0; // index of the oldest sample
    this.length = 0;
  }
  clear() { this.start = 0; this.length = 0; }
  push(tDevice, pos /* Float32Array(sensorCount*3) */) {
    const i = (this.start + this.length) % this.capacity;
    if (this.length < this.capacity) this.length++; else this.start = (this.start + 1) % this.capacity;
    this.t[i] = tDevice;
    this.pos.set(pos.subarray(0, this.sensorCount * 3), i * this.sensorCount * 3);
  }
  // Copies the samples of the last `windowS` seconds into the given arrays (x relative to the
  // newest sample, ≤ 0): time, value of sensor s axis a, and its velocity (mm/s, central
  // difference over ±`span` samples). Returns the number of samples written.
  series(windowS, sensor, axis, outT, outV, outVel, span = 2) {
    if (this.length === 0) return 0;
    const cap = this.capacity, n3 = this.sensorCount * 3;
    const newest = this.t[(this.start + this.length - 1) % cap];
    let first = 0;
    while (first < this.length - 1 && this.t[(this.start + first) % cap] < newest - windowS - 1e-9) first++; // inclusive, despite rounding of t
    const n = Math.min(this.length - first, outT.length);
    first = this.length - n;
    for (let k = 0; k < n; k++) {
      const i = (this.start + first + k) % cap;
      outT[k] = this.t[i] - newest;
      outV[k] = this.pos[i * n3 + sensor * 3 + axis];
    }
    for (let k = 0; k < n; k++) {
      const a = Math.max(0, k - span), b = Math.min(n - 1, k + span);
      const dt = outT[b] - outT[a];
      outVel[k] = dt > 0 ? (outV[b] - outV[a]) / dt : NaN;
    }
    return n;
  }
  newest(sensor, axis) {
    if (this.length === 0) return NaN;
    const i = (this.start + this.length - 1) % this.capacity;
    return this.pos[i * this.sensorCount * 3 + sensor * 3 + axis];
  }
}

// Sequence bookkeeping: frames received in order, gaps (frames that never arrived) and
// discontinuities (seeks, replay restarts: backward jumps or forward jumps over `jumpFrames`).
export class SeqTracker {
  constructor(keep = 2000) { this.keep = keep; this.recent = []; this.reset(); }
  reset() { this.lastSeq = -1; this.step = 1; this.gaps = 0; this.discontinuities = 0; this.recent.length = 0; this.jumpExpectedUntil = 0; }
  // After a seek: the next irregular step (within `forMs`) is the seek, not lost frames.
  expectJump(nowMs, forMs = 3000) { this.jumpExpectedUntil = nowMs + forMs; }
  // step: expected seq increment (the server's decimation factor).
  push(seq, step, jumpFrames, nowMs = 0) {
    this.step = step;
    if (this.lastSeq >= 0) {
      const d = seq - this.lastSeq;
      const expected = nowMs < this.jumpExpectedUntil;
      if (d <= 0 || d > jumpFrames || (expected && d !== step)) { this.discontinuities++; this.jumpExpectedUntil = 0; }
      else if (d > step) this.gaps += Math.round(d / step) - 1;
    }
    this.lastSeq = seq;
    this.recent.push(seq);
    if (this.recent.length > this.keep) this.recent.splice(0, this.recent.length - this.keep);
  }
}
