// Midsagittal cut of a triangle mesh: the segments where the mesh crosses the plane y = y0
// (head frame: x anterior, y left, z up), as (x, z) pairs. No DOM dependency.

// Writes segments into `out` (Float32Array, 4 numbers per segment: x0 z0 x1 z1) and returns
// the segment count. `out` needs 4 × triangles capacity at most. A vertex exactly on the plane
// counts as the positive side, so each crossing edge is found once and no segment degenerates.
export function sliceMesh(positions, triangles, out, y0 = 0) {
  let n = 0;
  const cap = out.length >> 2;
  for (let t = 0; t < triangles.length; t += 3) {
    const a = triangles[t] * 3, b = triangles[t + 1] * 3, c = triangles[t + 2] * 3;
    const da = positions[a + 1] - y0, db = positions[b + 1] - y0, dc = positions[c + 1] - y0;
    const sa = da >= 0, sb = db >= 0, sc = dc >= 0;
    if (sa === sb && sb === sc) continue;
    if (n >= cap) break;
    // the lone vertex is the one whose side differs from the other two
    let p, q, r, dp, dq, dr;
    if (sa !== sb && sa !== sc) { p = a; q = b; r = c; dp = da; dq = db; dr = dc; }
    else if (sb !== sa && sb !== sc) { p = b; q = c; r = a; dp = db; dq = dc; dr = da; }
    else { p = c; q = a; r = b; dp = dc; dq = da; dr = db; }
    const u = dp / (dp - dq), w = dp / (dp - dr);
    const o = n * 4;
    out[o] = positions[p] + u * (positions[q] - positions[p]);
    out[o + 1] = positions[p + 2] + u * (positions[q + 2] - positions[p + 2]);
    out[o + 2] = positions[p] + w * (positions[r] - positions[p]);
    out[o + 3] = positions[p + 2] + w * (positions[r + 2] - positions[p + 2]);
    n++;
  }
  return n;
}

// Distance from one contour (segments `a`, count na) to another (`b`, nb): for each endpoint of
// a, the distance to the nearest segment of b. Returns {meanMm, maxMm} (NaN when either is empty).
export function contourDistance(a, na, b, nb) {
  if (na === 0 || nb === 0) return { meanMm: NaN, maxMm: NaN };
  let sum = 0, max = 0, count = 0;
  for (let i = 0; i < na * 4; i += 2) {
    const px = a[i], pz = a[i + 1];
    let best = Infinity;
    for (let j = 0; j < nb * 4; j += 4) {
      const d = pointSegmentDistanceSq(px, pz, b[j], b[j + 1], b[j + 2], b[j + 3]);
      if (d < best) best = d;
    }
    const d = Math.sqrt(best);
    sum += d; count++;
    if (d > max) max = d;
  }
  return { meanMm: sum / count, maxMm: max };
}

export function pointSegmentDistanceSq(px, pz, x0, z0, x1, z1) {
  const dx = x1 - x0, dz = z1 - z0;
  const len2 = dx * dx + dz * dz;
  let t = len2 > 0 ? ((px - x0) * dx + (pz - z0) * dz) / len2 : 0;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  const ex = x0 + t * dx - px, ez = z0 + t * dz - pz;
  return ex * ex + ez * ez;
}

// One boundary of a mesh cut as an open polyline: the cut's segments (`segs`, `n`, as from
// sliceMesh) sampled every `stepMm` along x, keeping per sample the lowest (side = -1) or highest
// (side = +1) crossing. For the maxilla, side -1 is the oral boundary (lingual side of the upper
// incisors, the vault); for the mandible, side +1 is the lingual side of the lower incisors and
// the floor. The polyline runs anterior (large x) to posterior and starts at the incisal tip:
// the extreme sample (lowest for -1, highest for +1) in the anterior half; what lies anterior of
// the tip is the labial face, not part of the oral contour. Returns a Float32Array of (x, z)
// pairs (empty when n = 0). Gaps in x wider than 3 steps (nothing cut there) end the polyline.
export function cutBoundary(segs, n, side, stepMm = 0.5) {
  if (n === 0) return new Float32Array(0);
  let x0 = Infinity, x1 = -Infinity;
  for (let i = 0; i < n * 4; i += 2) { if (segs[i] < x0) x0 = segs[i]; if (segs[i] > x1) x1 = segs[i]; }
  const m = Math.max(2, Math.floor((x1 - x0) / stepMm) + 1);
  const z = new Float64Array(m).fill(NaN);
  for (let i = 0; i < n * 4; i += 4) {
    let ax = segs[i], az = segs[i + 1], bx = segs[i + 2], bz = segs[i + 3];
    if (ax > bx) { [ax, bx] = [bx, ax]; [az, bz] = [bz, az]; }
    const k0 = Math.ceil((ax - x0) / stepMm - 1e-9), k1 = Math.floor((bx - x0) / stepMm + 1e-9);
    for (let k = Math.max(0, k0); k <= Math.min(m - 1, k1); k++) {
      const x = x0 + k * stepMm;
      // a vertical segment (both ends at this x) contributes its extreme end
      const zz = bx > ax ? az + ((x - ax) / (bx - ax)) * (bz - az) : (side < 0 ? Math.min(az, bz) : Math.max(az, bz));
      if (Number.isNaN(z[k]) || (side < 0 ? zz < z[k] : zz > z[k])) z[k] = zz;
    }
  }
  // the incisal tip: the extreme sample of the anterior half
  let tip = -1;
  for (let k = m - 1; k >= Math.floor(m / 2); k--) {
    if (Number.isNaN(z[k])) continue;
    if (tip < 0 || (side < 0 ? z[k] < z[tip] : z[k] > z[tip])) tip = k;
  }
  if (tip < 0) tip = m - 1;
  const out = [];
  let gap = 0;
  for (let k = tip; k >= 0; k--) {
    if (Number.isNaN(z[k])) { if (++gap > 3 && out.length) break; continue; }
    gap = 0;
    out.push(x0 + k * stepMm, z[k]);
  }
  return Float32Array.from(out);
}
