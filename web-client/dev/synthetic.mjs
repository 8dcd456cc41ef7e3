// Procedural demo geometry and motion for the mock server, the fixtures and the benchmark.
// Head frame, mm: origin at the upper incisor edge, x anterior, y left, z up. Not anatomy:
// a tapered, flattened tube for the tongue, a horseshoe for the mandible, a dome for the palate
// (spec rig.md "Meshes": no redistributable MRI mesh exists).

const TAU = Math.PI * 2;

// Midsagittal bind curve of the tongue, root -> tip (x, z), sampled by Catmull-Rom.
const TONGUE_KNOTS = [[-68, -34], [-60, -10], [-44, 2], [-28, 2], [-14, -4], [-5, -10]];

function curveAt(knots, s) {
  const n = knots.length - 1;
  const f = Math.min(Math.max(s, 0), 1) * n;
  const i = Math.min(Math.floor(f), n - 1);
  const t = f - i;
  const p = (k) => knots[Math.min(Math.max(k, 0), n)];
  const p0 = p(i - 1), p1 = p(i), p2 = p(i + 1), p3 = p(i + 2);
  const cr = (a, b, c, d) => 0.5 * (2 * b + (-a + c) * t + (2 * a - 5 * b + 4 * c - d) * t * t + (-a + 3 * b - 3 * c + d) * t * t * t);
  return [cr(p0[0], p1[0], p2[0], p3[0]), cr(p0[1], p1[1], p2[1], p3[1])];
}

// A tube swept along the bind curve: `rings` cross-sections of `around` vertices, plus one cap
// vertex at each end. Returns {vertices: Float32Array, triangles: Uint32Array, s: Float32Array
// (curve parameter of each vertex, 0 root .. 1 tip), up: Float32Array (0 lower .. 1 upper surface)}.
export function makeTongue(rings = 60, around = 52) {
  const n = rings * around + 2;
  const v = new Float32Array(n * 3), sv = new Float32Array(n), up = new Float32Array(n);
  for (let r = 0; r < rings; r++) {
    const s = r / (rings - 1);
    const [cx, cz] = curveAt(TONGUE_KNOTS, s);
    const [nx0, nz0] = curveAt(TONGUE_KNOTS, Math.min(s + 0.01, 1));
    const [px0, pz0] = curveAt(TONGUE_KNOTS, Math.max(s - 0.01, 0));
    let tx = nx0 - px0, tz = nz0 - pz0;
    const tl = Math.hypot(tx, tz); tx /= tl; tz /= tl;
    const nx = -tz, nz = tx; // in-plane normal, pointing up/back
    const halfW = 4 + 19 * Math.sin(Math.PI * Math.min(0.5 + 0.55 * (1 - s), 1)) * (1 - 0.25 * s);
    const halfH = 2.5 + 10 * Math.sqrt(Math.sin(Math.PI * (0.15 + 0.8 * s))) * (1 - 0.7 * s);
    for (let a = 0; a < around; a++) {
      const phi = (a / around) * TAU;
      const c = Math.cos(phi), sn = Math.sin(phi);
      // flattened superellipse, centred below the curve so the curve is the upper surface minus 3 mm
      const e = Math.sign(c) * Math.pow(Math.abs(c), 0.7);
      const w = Math.sign(sn) * Math.pow(Math.abs(sn), 0.8);
      const off = e * halfH - halfH + 3;
      const i = r * around + a;
      v[i * 3] = cx + nx * off;
      v[i * 3 + 1] = w * halfW;
      v[i * 3 + 2] = cz + nz * off;
      sv[i] = s; up[i] = (e + 1) / 2;
    }
  }
  const root = rings * around, tip = root + 1;
  const [rx, rz] = curveAt(TONGUE_KNOTS, 0), [ex, ez] = curveAt(TONGUE_KNOTS, 1);
  v.set([rx - 1, 0, rz - 4], root * 3); sv[root] = 0; up[root] = 0.5;
  v.set([ex + 2.5, 0, ez - 1], tip * 3); sv[tip] = 1; up[tip] = 0.5;
  const tris = [];
  for (let r = 0; r + 1 < rings; r++) {
    for (let a = 0; a < around; a++) {
      const i0 = r * around + a, i1 = r * around + (a + 1) % around;
      const j0 = i0 + around, j1 = i1 + around;
      tris.push(i0, j0, i1, i1, j0, j1);
    }
  }
  for (let a = 0; a < around; a++) {
    tris.push(root, a, (a + 1) % around);
    const b = (rings - 1) * around;
    tris.push(tip, b + (a + 1) % around, b + a);
  }
  return { vertices: v, triangles: Uint32Array.from(tris), s: sv, up };
}

// Horseshoe tube: the mandible (below) or the upper dental arch.
export function makeArch({ z0 = -22, height = 14, thickness = 6, segments = 64, around = 12, depth = 58, halfWidth = 27 } = {}) {
  const verts = [], tris = [];
  for (let k = 0; k < segments; k++) {
    const phi = -Math.PI / 2 + (k / (segments - 1)) * Math.PI;
    const cx = -depth + depth * Math.cos(phi) + 1, cy = halfWidth * Math.sin(phi);
    const ox = Math.cos(phi), oy = Math.sin(phi); // outward normal of the arch in the xy plane
    for (let a = 0; a < around; a++) {
      const th = (a / around) * TAU;
      const rOut = (thickness / 2) * Math.cos(th), rz = (height / 2) * Math.sin(th);
      verts.push(cx + ox * rOut, cy + oy * rOut, z0 + rz);
    }
  }
  for (let k = 0; k + 1 < segments; k++) for (let a = 0; a < around; a++) {
    const i0 = k * around + a, i1 = k * around + (a + 1) % around, j0 = i0 + around, j1 = i1 + around;
    tris.push(i0, i1, j0, i1, j1, j0);
  }
  return { vertices: Float32Array.from(verts), triangles: Uint32Array.from(tris) };
}

// Palate dome height above the incisal plane at x (mm) on the midline.
export function palateHeight(x) {
  const u = (x + 58) / 56; // 0 at the back, 1 behind the incisors
  if (u <= 0 || u >= 1) return u >= 1 ? 2 : 9;
  return 2 + 13 * Math.pow(Math.sin(Math.PI * Math.pow(u, 0.8)), 0.6) - 4 * u;
}

export function makePalate(nx = 40, ny = 24) {
  const verts = [], tris = [];
  for (let i = 0; i < nx; i++) {
    const x = -58 + (i / (nx - 1)) * 56;
    const hw = 24 * Math.sqrt(Math.max(0, 1 - Math.pow((x + 58) / 58 - 1, 2))) + 2;
    for (let j = 0; j < ny; j++) {
      const yv = -1 + (2 * j) / (ny - 1);
      const h = palateHeight(x) * Math.sqrt(Math.max(0, 1 - yv * yv)) + 1.5;
      verts.push(x, yv * hw, h);
    }
  }
  for (let i = 0; i + 1 < nx; i++) for (let j = 0; j + 1 < ny; j++) {
    const a = i * ny + j, b = a + 1, c = a + ny, d = c + 1;
    tris.push(a, c, b, b, c, d);
  }
  const contour = [];
  for (let k = 0; k <= 60; k++) { const x = -58 + (k / 60) * 56; contour.push([x, palateHeight(x) + 1.5]); }
  return { vertices: Float32Array.from(verts), triangles: Uint32Array.from(tris), contour };
}

export const SENSORS = [
  { name: 'T1', role: 'tongue_tip' }, { name: 'T2', role: 'tongue_blade' }, { name: 'T3', role: 'tongue_dorsum' },
  { name: 'JAW', role: 'lower_incisor' }, { name: 'UL', role: 'upper_lip' }, { name: 'LL', role: 'lower_lip' },
  { name: 'T4', role: 'tongue_lateral' }, { name: 'REF_L', role: 'reference' }, { name: 'REF_R', role: 'reference' },
  { name: 'NOSE', role: 'reference' }, { name: 'UI', role: 'upper_incisor' }, { name: 'SPARE', role: 'unused' },
].map((s, i) => ({ ...s, channel: i + 1 }));

export const JAW_HINGE = [-82, 0, 4]; // x, y, z of the condyle axis (lateral, along y)

// The synthetic articulation at time t (s): coil displacements and the jaw angle. Quasi-periodic
// syllable-like movement so plots and trails look alive.
export function motionAt(t) {
  const syl = Math.sin(TAU * 2.1 * t), slow = Math.sin(TAU * 0.37 * t + 0.6), fast = Math.sin(TAU * 4.3 * t + 1.1);
  return {
    jawDeg: 6 + 5 * syl + 1.5 * slow, // opening angle, positive opens (rotates the chin down)
    tip: [2.5 * slow + 1.5 * fast, 0.8 * Math.sin(TAU * 0.9 * t), 5 * Math.max(fast, -0.3) + 2 * syl],
    blade: [1.5 * slow, 0.4 * Math.sin(TAU * 1.3 * t), 3.5 * Math.sin(TAU * 2.1 * t + 2.2)],
    dorsum: [-2 * slow, 0, 4 * Math.sin(TAU * 1.05 * t + 0.3)],
    lips: 3 * Math.max(0, Math.sin(TAU * 0.8 * t)),
  };
}

export function jawMatrix(jawDeg) {
  const a = (jawDeg * Math.PI) / 180, c = Math.cos(a), s = Math.sin(a);
  // rotation about the lateral (y) axis through the hinge; positive angle lowers the chin
  // (x anterior, z up: rotating +x toward -z is a positive rotation about +y).
  const [hx, , hz] = JAW_HINGE;
  const R = [c, 0, s, 0, 1, 0, -s, 0, c];
  const tx = hx - (R[0] * hx + R[2] * hz), tz = hz - (R[6] * hx + R[8] * hz);
  return Float32Array.from([R[0], R[1], R[2], tx, R[3], R[4], R[5], 0, R[6], R[7], R[8], tz]);
}

export function transformPoint(m, p) {
  return [m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3], m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7], m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]];
}

// Deforms the tongue: each hooked region follows its coil's displacement with a smooth weight
// along the curve; the whole tongue is carried by half the jaw rotation.
export class SyntheticTongue {
  constructor(tongue) {
    this.rest = tongue.vertices; this.s = tongue.s; this.up = tongue.up;
    this.out = new Float32Array(tongue.vertices.length);
    const n = tongue.s.length;
    this.w = new Float32Array(n * 3);
    const centres = [0.92, 0.62, 0.32], width = 0.17;
    for (let i = 0; i < n; i++) {
      let tot = 0;
      const ws = centres.map((c) => Math.exp(-Math.pow((this.s[i] - c) / width, 2)));
      for (const x of ws) tot += x;
      const fade = Math.min(1, this.s[i] / 0.25); // the root stays put
      for (let k = 0; k < 3; k++) this.w[i * 3 + k] = (ws[k] / Math.max(tot, 1e-6)) * fade;
    }
    // coil bind positions: on the upper surface at the hook centres, y = 0
    this.bind = centres.map((c) => { const [x, z] = curveAt(TONGUE_KNOTS, c); return [x, 0, z + 3]; });
  }
  apply(motion) {
    const d = [motion.tip, motion.blade, motion.dorsum];
    const jaw = jawMatrix(motion.jawDeg * 0.5);
    const r = this.rest, o = this.out, w = this.w;
    for (let i = 0, n = this.s.length; i < n; i++) {
      const w0 = w[i * 3], w1 = w[i * 3 + 1], w2 = w[i * 3 + 2];
      const x = r[i * 3] + w0 * d[0][0] + w1 * d[1][0] + w2 * d[2][0];
      const y = r[i * 3 + 1] + w0 * d[0][1] + w1 * d[1][1] + w2 * d[2][1];
      const z = r[i * 3 + 2] + w0 * d[0][2] + w1 * d[1][2] + w2 * d[2][2];
      o[i * 3] = jaw[0] * x + jaw[2] * z + jaw[3];
      o[i * 3 + 1] = y;
      o[i * 3 + 2] = jaw[8] * x + jaw[10] * z + jaw[11];
    }
    return o;
  }
  // Coil positions consistent with the deformed mesh (same jaw carriage).
  coils(motion) {
    const jaw = jawMatrix(motion.jawDeg * 0.5);
    const d = [motion.tip, motion.blade, motion.dorsum];
    return this.bind.map((b, k) => transformPoint(jaw, [b[0] + d[k][0], b[1] + d[k][1], b[2] + d[k][2]]));
  }
}
