// The display-only one-euro filter (src/state/one_euro.js): passes the first sample and constant
// signals through, smooths jitter at rest, lags a steady ramp by about its time constant (the
// delay it reports), lags less when moving fast, starts over at gaps, jumps and missing samples.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { OneEuro, OneEuroVec3, SMOOTHING } from '../src/state/one_euro.js';

const near = (a, b, tol, msg) => assert.ok(Math.abs(a - b) <= tol, `${msg}: ${a} vs ${b} (±${tol})`);
const RATE = 200;

test('one-euro: first sample and a constant signal pass unchanged', () => {
  const f = new OneEuro({ minCutoffHz: 1, beta: 0 });
  assert.equal(f.filter(5, 0), 5);
  for (let i = 1; i < 100; i++) assert.equal(f.filter(5, i / RATE), 5);
});

test('one-euro: jitter at rest is reduced', () => {
  const f = new OneEuro({ minCutoffHz: 1, beta: 0.02 });
  let rawVar = 0, outVar = 0, seed = 1;
  const rnd = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647 - 0.5; };
  for (let i = 0; i < 2000; i++) {
    const x = 10 + 0.2 * rnd();
    const y = f.filter(x, i / RATE);
    if (i > 200) { rawVar += (x - 10) ** 2; outVar += (y - 10) ** 2; }
  }
  assert.ok(outVar < rawVar / 10, `jitter power ${outVar} vs raw ${rawVar}`);
});

test('one-euro: a steady ramp lags by about the reported delay; faster motion, less lag', () => {
  const lagMs = (beta, speed) => {
    const f = new OneEuro({ minCutoffHz: 2, beta, dCutoffHz: 1 });
    let y = 0;
    for (let i = 0; i < 4 * RATE; i++) y = f.filter(speed * i / RATE, i / RATE);
    const t = (4 * RATE - 1) / RATE;
    return { lag: (speed * t - y) / speed * 1000, reported: f.delayMs() };
  };
  const still = lagMs(0, 10); // beta 0: a plain first-order low-pass at 2 Hz, time constant 79.6 ms
  near(still.reported, 1000 / (2 * Math.PI * 2), 1e-9, 'reported delay at beta 0');
  near(still.lag, still.reported, 6, 'measured lag of a ramp (discrete filter: within a frame)');
  const fast = lagMs(0.05, 200);
  assert.ok(fast.lag < still.lag / 2, `lag at 200 mm/s with beta 0.05: ${fast.lag} ms`);
  near(fast.lag, fast.reported, 6, 'the reported delay follows the adapted cutoff');
});

test('one-euro: a missing sample or a jump in time starts over at the raw value', () => {
  const f = new OneEuro({ minCutoffHz: 1, beta: 0 });
  f.filter(0, 0); f.filter(0, 0.005);
  assert.ok(Number.isNaN(f.filter(NaN, 0.01)));
  assert.equal(f.filter(7, 0.015), 7, 'after a missing sample');
  f.filter(7, 0.02);
  assert.equal(f.filter(-3, 2.5), -3, 'after a gap of over 1 s');
  f.filter(-3, 2.505);
  assert.equal(f.filter(4, 1.0), 4, 'time going back (a seek)');
});

test('one-euro vec3: per coil, the speed of the position drives the cutoff; NaN coils pass; reset', () => {
  const n = 3, f = new OneEuroVec3(n, SMOOTHING.medium);
  const out = new Float32Array(n * 3);
  const pos = new Float32Array(n * 3);
  for (let i = 0; i < RATE; i++) {
    const t = i / RATE;
    pos.set([50 * t, 0, 0], 0);          // coil 0 moves at 50 mm/s along x
    pos.set([1, 2, 3], 3);               // coil 1 is still
    pos.set([NaN, NaN, NaN], 6);         // coil 2 has no pose
    f.filter(pos, t, out);
  }
  assert.deepEqual(Array.from(out.subarray(3, 6)), [1, 2, 3]);
  assert.ok(out.subarray(6, 9).every(Number.isNaN));
  assert.ok(out[0] < pos[0] && out[0] > pos[0] - 5, `moving coil lags a little: ${out[0]} vs ${pos[0]}`);
  assert.equal(out[1], 0); assert.equal(out[2], 0); // no smearing across axes
  const dMoving = f.delayMs([0]), dStill = f.delayMs([1]);
  assert.ok(dMoving < dStill, `moving ${dMoving} ms < still ${dStill} ms`);
  near(dStill, f.maxDelayMs(), 1e-6, 'a still coil has the largest delay');
  assert.ok(Number.isNaN(f.delayMs([2])), 'no delay for a coil without a pose');
  f.reset();
  pos.set([100, 0, 0], 0);
  f.filter(pos, 5, out);
  assert.equal(out[0], 100, 'after reset: the raw position');
});
