// Targets in the midsagittal view (y = 0 projection, like the coils): a sphere or path target as
// its inner circle (radius_mm) and a faint outer ring (outer_mm) at the centre's (x, z); an
// oscillating path's from → to line; a contour target as its segments with the inside band.
// Coloured by score, grey when inactive; a hit draws a ring expanding from radius to outer.
import { scoreColor } from './target_style.js';

export function drawTargets2d(ctx, X, Z, s, targets, now) {
  const set = targets.set;
  if (!set) return;
  ctx.save();
  ctx.font = '10.5px system-ui, sans-serif';
  for (const t of set.targets) {
    const live = targets.byName.get(t.name);
    const active = live ? live.active : !set.sequence;
    const color = scoreColor(live ? live.score : NaN, active);
    const cue = targets.cue(t.name, now);
    if (t.shape === 'contour') { drawContour(ctx, X, Z, s, t, color, active, cue); continue; }
    if (t.path?.kind === 'oscillate') {
      ctx.strokeStyle = 'rgba(160, 170, 185, 0.55)'; ctx.lineWidth = 1; ctx.setLineDash([2, 3]);
      ctx.beginPath(); ctx.moveTo(X(t.path.from[0]), Z(t.path.from[2])); ctx.lineTo(X(t.path.to[0]), Z(t.path.to[2])); ctx.stroke();
      ctx.setLineDash([]);
    }
    const c = live?.centre || t.center || t.path?.from;
    if (!c) continue; // a recording path before its first scored frame
    const px = X(c[0]), pz = Z(c[2]);
    const r = Math.max(1, t.radiusMm * s), ro = Math.max(r, t.outerMm * s); // a loaded file's radii are not checked here
    ctx.strokeStyle = color; ctx.globalAlpha = 0.45; ctx.lineWidth = 1; ctx.setLineDash([3, 3]);
    ctx.beginPath(); ctx.arc(px, pz, ro, 0, Math.PI * 2); ctx.stroke(); ctx.setLineDash([]);
    ctx.globalAlpha = active ? 0.28 : 0.12; ctx.fillStyle = color;
    ctx.beginPath(); ctx.arc(px, pz, r, 0, Math.PI * 2); ctx.fill();
    ctx.globalAlpha = 1; ctx.lineWidth = live?.inside ? 2.5 : 1.5;
    ctx.beginPath(); ctx.arc(px, pz, r, 0, Math.PI * 2); ctx.stroke();
    if (cue > 0) ring(ctx, px, pz, r + (ro - r) * (1 - cue) + 2, cue);
    ctx.fillStyle = active ? '#e6edf3' : '#8a95a3';
    ctx.fillText(t.name, px + r + 3, pz - r - 2);
  }
  ctx.restore();
}

function ring(ctx, x, z, r, cue) {
  ctx.strokeStyle = `rgba(120, 255, 160, ${cue.toFixed(3)})`; ctx.lineWidth = 2 + 3 * cue;
  ctx.beginPath(); ctx.arc(x, z, r, 0, Math.PI * 2); ctx.stroke();
}

function drawContour(ctx, X, Z, s, t, color, active, cue) {
  const seg = t.segments;
  if (!seg || seg.length < 4) return;
  const path = () => { ctx.beginPath(); for (let i = 0; i + 3 < seg.length; i += 4) { ctx.moveTo(X(seg[i]), Z(seg[i + 1])); ctx.lineTo(X(seg[i + 2]), Z(seg[i + 3])); } };
  ctx.lineCap = 'round'; ctx.lineJoin = 'round';
  // the inside band: radius_mm either side of the contour
  ctx.strokeStyle = color; ctx.globalAlpha = active ? 0.22 : 0.1; ctx.lineWidth = Math.max(2, 2 * t.radiusMm * s); path(); ctx.stroke();
  ctx.globalAlpha = 1; ctx.lineWidth = 1.6; ctx.setLineDash([6, 3]); path(); ctx.stroke(); ctx.setLineDash([]);
  if (cue > 0) { ctx.strokeStyle = `rgba(120, 255, 160, ${(0.8 * cue).toFixed(3)})`; ctx.lineWidth = Math.max(3, 2 * t.radiusMm * s) + 10 * (1 - cue); path(); ctx.stroke(); }
  ctx.fillStyle = active ? '#e6edf3' : '#8a95a3';
  ctx.fillText(t.name, X(seg[0]) + 4, Z(seg[1]) - 6);
}
