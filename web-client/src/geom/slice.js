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
