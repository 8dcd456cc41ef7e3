// Colours of targets, shared by the 3D view, the midsagittal view and the score panel: grey while
// a target is not active (not the current trial's), red at score 0 through yellow to green at 1.
export const INACTIVE = '#6b7684';

export function scoreColor(score, active = true) {
  if (!active || !Number.isFinite(score)) return INACTIVE;
  const s = Math.max(0, Math.min(1, score));
  return `hsl(${Math.round(120 * s)}, 78%, ${Math.round(48 + 6 * s)}%)`;
}

// the same as 0xRRGGBB for three.js materials
export function scoreColorHex(score, active = true) {
  if (!active || !Number.isFinite(score)) return 0x6b7684;
  const s = Math.max(0, Math.min(1, score));
  const h = (120 * s) / 360, l = (48 + 6 * s) / 100, sat = 0.78;
  const q = l < 0.5 ? l * (1 + sat) : l + sat - l * sat, p = 2 * l - q;
  const ch = (t) => { t = (t + 1) % 1; return t < 1 / 6 ? p + (q - p) * 6 * t : t < 1 / 2 ? q : t < 2 / 3 ? p + (q - p) * (2 / 3 - t) * 6 : p; };
  return (Math.round(ch(h + 1 / 3) * 255) << 16) | (Math.round(ch(h) * 255) << 8) | Math.round(ch(h - 1 / 3) * 255);
}
