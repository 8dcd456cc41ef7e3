// The one-euro filter (Casiez, Roussel, Vogel, CHI 2012): a first-order low-pass whose cutoff
// rises with the signal's speed, so a still coil stops jittering while a moving one lags little.
// Display only: the viewer smooths the coil positions it draws, never what it sends, and the
// server scores the raw poses anyway. DOM-free.
//
// Time is the frame's device time (t_device, s), so the filter behaves the same whatever the
// subscribed rate and however late frames arrive. A step back in time or one of over 1 s (a seek,
// a replay loop, a paused source resumed) and a missing sample start the filter over.

const alpha = (cutoffHz, dt) => { const tau = 1 / (2 * Math.PI * cutoffHz); return 1 / (1 + tau / dt); };

export class OneEuro {
  // minCutoffHz: the cutoff at rest (lower: smoother, more lag); beta: cutoff increase per unit
  // of speed (per mm/s here); dCutoffHz: the cutoff of the speed estimate itself.
  constructor({ minCutoffHz = 2, beta = 0.02, dCutoffHz = 1 } = {}) {
    this.minCutoffHz = minCutoffHz; this.beta = beta; this.dCutoffHz = dCutoffHz;
    this.reset();
  }
  reset() { this.t = NaN; this.x = NaN; this.dx = 0; this.cutoffHz = this.minCutoffHz; }

  filter(value, t) {
    if (!Number.isFinite(value)) { this.reset(); return value; }
    const dt = t - this.t;
    if (!(dt > 0 && dt <= 1)) { // the first sample, or time jumped: no history to smooth with
      this.t = t; this.x = value; this.dx = 0; this.cutoffHz = this.minCutoffHz; return value;
    }
    const rawDx = (value - this.x) / dt;
    this.dx += alpha(this.dCutoffHz, dt) * (rawDx - this.dx);
    this.cutoffHz = this.minCutoffHz + this.beta * Math.abs(this.dx);
    this.x += alpha(this.cutoffHz, dt) * (value - this.x);
    this.t = t;
    return this.x;
  }

  // The lag a first-order low-pass adds to a steady ramp is its time constant 1 / (2π fc): the
  // delay this filter adds right now (largest at rest, at minCutoffHz), in ms.
  delayMs() { return 1000 / (2 * Math.PI * this.cutoffHz); }
}

// Filters N 3-D positions (a CoilFrame's pos) into `out`: one filter per coordinate, with the
// speed of the position vector (not each axis) driving the cutoff, so that a coil moving along
// one axis is not smoothed more across the others.
export class OneEuroVec3 {
  constructor(n, params = {}) { this.params = { minCutoffHz: 2, beta: 0.02, dCutoffHz: 1, ...params }; this.resize(n); }
  resize(n) {
    this.n = n;
    this.t = new Float64Array(n).fill(NaN); this.x = new Float64Array(n * 3).fill(NaN);
    this.speed = new Float64Array(n); this.cutoff = new Float64Array(n).fill(this.params.minCutoffHz);
  }
  setParams(p) { Object.assign(this.params, p); this.resize(this.n); }
  reset() { this.resize(this.n); }

  // pos: Float32Array(n * 3) with NaN for missing coils; t: device time, s
  filter(pos, t, out, count = this.n) {
    const { minCutoffHz, beta, dCutoffHz } = this.params;
    for (let i = 0; i < Math.min(count, this.n); i++) {
      const k = i * 3, px = pos[k], py = pos[k + 1], pz = pos[k + 2];
      const dt = t - this.t[i];
      if (!Number.isFinite(px) || !Number.isFinite(py) || !Number.isFinite(pz) || !(dt > 0 && dt <= 1) || !Number.isFinite(this.x[k])) {
        // a missing coil, the first sample or a jump in time: start over at the raw position
        out[k] = px; out[k + 1] = py; out[k + 2] = pz;
        this.x[k] = px; this.x[k + 1] = py; this.x[k + 2] = pz;
        this.t[i] = Number.isFinite(px) ? t : NaN; this.speed[i] = 0; this.cutoff[i] = minCutoffHz;
        continue;
      }
      const dX = px - this.x[k], dY = py - this.x[k + 1], dZ = pz - this.x[k + 2];
      const rawSpeed = Math.hypot(dX, dY, dZ) / dt;
      this.speed[i] += alpha(dCutoffHz, dt) * (rawSpeed - this.speed[i]);
      const fc = minCutoffHz + beta * this.speed[i];
      const a = alpha(fc, dt);
      this.x[k] += a * dX; this.x[k + 1] += a * dY; this.x[k + 2] += a * dZ;
      out[k] = this.x[k]; out[k + 1] = this.x[k + 1]; out[k + 2] = this.x[k + 2];
      this.t[i] = t; this.cutoff[i] = fc;
    }
  }

  // the delay (ms) added to coil i right now; the mean over `indices` when given a list
  delayMs(indices) {
    const list = indices ?? [...Array(this.n).keys()];
    let s = 0, m = 0;
    for (const i of list) if (i < this.n && Number.isFinite(this.t[i])) { s += 1000 / (2 * Math.PI * this.cutoff[i]); m++; }
    return m ? s / m : NaN;
  }
  maxDelayMs() { return 1000 / (2 * Math.PI * this.params.minCutoffHz); }
}

// The strengths offered in the UI: the cutoff at rest and the speed coefficient (per mm/s).
export const SMOOTHING = {
  light: { minCutoffHz: 4, beta: 0.05 },
  medium: { minCutoffHz: 2, beta: 0.02 },
  strong: { minCutoffHz: 1, beta: 0.01 },
};
