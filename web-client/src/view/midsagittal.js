// The midsagittal 2D view (y = 0, anterior to the right, up is up): tongue contour cut from the
// deformed mesh, palate contour, jaw cut, lips, coils (projected, with their axis), an optional
// target contour and the distance to it; the template tongue (a ghost) as its own cut, dashed
// violet, with its coils as hollow circles. Canvas 2D: works without WebGL.
//
// The palate is an open upper contour, from the first of: /api/mesh's measured palate_contour,
// the server's live `palate` estimate, the oral boundary of the maxilla mesh's cut (the lingual
// side of the upper incisors and the vault; the cut itself is a closed loop through the nasal
// side). The jaw likewise shows the upper (oral) boundary of the mandible's cut.
import { sliceMesh, contourDistance, cutBoundary } from '../geom/slice.js';
import { applyJaw } from '../protocol/mesh_decoder.js';

export class Midsagittal {
  constructor(canvas, legendEl = null) {
    this.canvas = canvas; this.legendEl = legendEl; this.legendKey = null;
    this.ctx = canvas.getContext('2d');
    this.view = { x0: -100, x1: 40, z0: -55, z1: 40 }; // mm, refit from the topology
    this.tongueSegs = new Float32Array(0); this.tongueN = 0;
    this.jawSegs = new Float32Array(0); this.jawN = 0;
    this.palateLine = null; this.palateSource = ''; // (x, z) pairs anterior → posterior
    this.measuredPalate = null; this.livePalate = null; this.meshPalate = null;
    this.jawLine = null;
    this.target = null; this.targetN = 0;
    // the template tongue: its cut (same slicing as the live tongue) and coils, drawn while shown
    this.ghostSegs = new Float32Array(0); this.ghostN = 0; this.ghostVisible = false; this.ghostCoils = null; this.ghostSkip = new Set();
    this.distance = { meanMm: NaN, maxMm: NaN };
    this.overlays = []; // (ctx, X, Z, s) → draws over the contours, under the coils (targets)
    this.xf = null; // the last draw's mm → pixel mapping, for clicks
    this.dirty = true;
    new ResizeObserver(() => { this.resize(); }).observe(canvas);
    this.resize();
  }

  resize() {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = Math.max(1, this.canvas.clientWidth), h = Math.max(1, this.canvas.clientHeight);
    this.canvas.width = Math.round(w * dpr); this.canvas.height = Math.round(h * dpr);
    this.cssW = w; this.cssH = h; this.dpr = dpr;
    this.dirty = true;
  }

  setTopology(topo) {
    this.topo = topo;
    if (!topo) { this.tongueN = this.jawN = this.ghostN = 0; this.jawLine = null; this.measuredPalate = this.meshPalate = null; this.choosePalate(); return; }
    this.tongueSegs = new Float32Array((topo.tongue.triangles.length / 3) * 4);
    this.ghostSegs = new Float32Array(this.tongueSegs.length); this.ghostN = 0;
    if (topo.jaw) { this.jawSegs = new Float32Array((topo.jaw.triangles.length / 3) * 4); this.jawWork = new Float32Array(topo.jaw.vertices.length); }
    this.measuredPalate = topo.palateContour && topo.palateContour.length >= 4 ? topo.palateContour : null;
    this.meshPalate = null;
    if (topo.palate) {
      const segs = new Float32Array((topo.palate.triangles.length / 3) * 4);
      const n = sliceMesh(topo.palate.vertices, topo.palate.triangles, segs);
      if (n) this.meshPalate = cutBoundary(segs, n, -1);
    }
    this.choosePalate();
    // fit the view around every part, with margins for lips and labels
    let x0 = Infinity, x1 = -Infinity, z0 = Infinity, z1 = -Infinity;
    for (const part of [topo.tongue, topo.jaw, topo.palate]) {
      if (!part) continue;
      const v = part.vertices;
      for (let i = 0; i < v.length; i += 3) { x0 = Math.min(x0, v[i]); x1 = Math.max(x1, v[i]); z0 = Math.min(z0, v[i + 2]); z1 = Math.max(z1, v[i + 2]); }
    }
    if (Number.isFinite(x0)) this.view = { x0: x0 - 12, x1: Math.max(x1, 0) + 30, z0: z0 - 20, z1: z1 + 25 };
    this.dirty = true;
  }

  setSensors(info) {
    this.sensors = info; this.dirty = true;
    this.ghostSkip = new Set(info.filter((s) => s.group === 'reference' || s.group === 'unused').map((s) => s.name));
  }

  // the template tongue's vertices (a kind-3 message; the live tongue's topology)
  updateGhost(positions) {
    if (!this.topo || !positions || positions.length !== this.topo.tongue.vertices.length) { this.ghostN = 0; return; }
    this.ghostN = sliceMesh(positions, this.topo.tongue.triangles, this.ghostSegs);
    if (this.ghostVisible) this.dirty = true;
  }
  setGhostCoils(sample) { this.ghostCoils = sample; if (this.ghostVisible) this.dirty = true; }
  setGhostVisible(on) { if (on !== this.ghostVisible) { this.ghostVisible = on; this.dirty = true; } }

  // The live palate estimate (a `palate` message); null forgets it (e.g. a new session).
  setLivePalate(contour) { this.livePalate = contour && contour.length >= 4 ? contour : null; this.choosePalate(); }

  choosePalate() {
    const [line, source] = this.measuredPalate ? [this.measuredPalate, 'measured']
      : this.livePalate ? [this.livePalate, 'live'] : this.meshPalate ? [this.meshPalate, 'mesh'] : [null, ''];
    this.palateLine = line; this.palateSource = source; this.dirty = true;
  }

  update(tonguePositions, jaw) {
    if (!this.topo) return;
    if (tonguePositions && tonguePositions.length === this.topo.tongue.vertices.length) {
      this.tongueN = sliceMesh(tonguePositions, this.topo.tongue.triangles, this.tongueSegs);
    }
    if (this.topo.jaw && jaw) {
      applyJaw(jaw, this.topo.jaw.vertices, this.jawWork);
      this.jawN = sliceMesh(this.jawWork, this.topo.jaw.triangles, this.jawSegs);
      this.jawLine = cutBoundary(this.jawSegs, this.jawN, +1);
    }
    if (this.target) this.distance = contourDistance(this.tongueSegs, this.tongueN, this.target, this.targetN);
    this.dirty = true;
  }

  setTarget() {
    if (this.tongueN === 0) return false;
    this.target = this.tongueSegs.slice(0, this.tongueN * 4); this.targetN = this.tongueN;
    this.distance = contourDistance(this.tongueSegs, this.tongueN, this.target, this.targetN);
    this.dirty = true; return true;
  }
  clearTarget() { this.target = null; this.targetN = 0; this.distance = { meanMm: NaN, maxMm: NaN }; this.dirty = true; }

  // CSS pixels of the canvas → midsagittal (x, z) mm (null before the first draw), and back
  toMm(px, py) { const t = this.xf; return t ? { x: (px - t.ox) / t.s, z: (t.oz - py) / t.s } : null; }
  toPx(x, z) { const t = this.xf; return t ? { px: t.ox + t.s * x, py: t.oz - t.s * z } : null; }

  draw(coils) {
    const { ctx, dpr, cssW: W, cssH: H } = this;
    const v = this.view;
    const s = Math.min(W / (v.x1 - v.x0), H / (v.z1 - v.z0));
    const ox = (W - s * (v.x1 - v.x0)) / 2 - s * v.x0, oz = (H - s * (v.z1 - v.z0)) / 2 + s * v.z1;
    const X = (x) => ox + s * x, Z = (z) => oz - s * z;
    this.xf = { ox, oz, s };
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#0f141a'; ctx.fillRect(0, 0, W, H);

    // 10 mm grid, axes through the incisor origin, scale bar
    ctx.lineWidth = 1; ctx.strokeStyle = '#1b232d'; ctx.beginPath();
    for (let x = Math.ceil(v.x0 / 10) * 10; x <= v.x1; x += 10) { ctx.moveTo(X(x), 0); ctx.lineTo(X(x), H); }
    for (let z = Math.ceil(v.z0 / 10) * 10; z <= v.z1; z += 10) { ctx.moveTo(0, Z(z)); ctx.lineTo(W, Z(z)); }
    ctx.stroke();
    ctx.strokeStyle = '#2c3948'; ctx.beginPath(); ctx.moveTo(X(0), 0); ctx.lineTo(X(0), H); ctx.moveTo(0, Z(0)); ctx.lineTo(W, Z(0)); ctx.stroke();
    // axis labels in mm: ticks every 10 mm (20 mm when the view is small), along the bottom and left
    ctx.font = '10px system-ui, sans-serif'; ctx.fillStyle = '#6b7684';
    const every = s * 10 < 28 ? 20 : 10;
    ctx.textAlign = 'center'; ctx.textBaseline = 'bottom';
    for (let x = Math.ceil(v.x0 / every) * every; x <= v.x1; x += every) if (X(x) > 34 && X(x) < W - 12) ctx.fillText(String(x), X(x), H - 3);
    ctx.textAlign = 'left'; ctx.textBaseline = 'middle';
    for (let z = Math.ceil(v.z0 / every) * every; z <= v.z1; z += every) if (Z(z) > 12 && Z(z) < H - 30) ctx.fillText(String(z), 3, Z(z));
    ctx.textBaseline = 'alphabetic'; ctx.fillStyle = '#8a95a3';
    ctx.textAlign = 'right'; ctx.fillText('x mm (anterior →)', W - 6, H - 16);
    ctx.textAlign = 'left'; ctx.fillText('z mm ↑', 3, 11);
    ctx.fillStyle = '#7d8896'; ctx.fillRect(34, H - 26, 10 * s, 2); ctx.fillText('10 mm', 34 + 10 * s + 5, H - 22);
    ctx.font = '11px system-ui, sans-serif';

    const segs = (a, n, color, width, dash) => {
      if (!n) return;
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash || []); ctx.lineCap = 'round';
      ctx.beginPath();
      for (let i = 0; i < n * 4; i += 4) { ctx.moveTo(X(a[i]), Z(a[i + 1])); ctx.lineTo(X(a[i + 2]), Z(a[i + 3])); }
      ctx.stroke(); ctx.setLineDash([]);
    };
    const polyline = (p, color, width) => {
      if (!p || p.length < 4) return;
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineCap = 'round'; ctx.lineJoin = 'round'; ctx.beginPath();
      for (let i = 0; i < p.length; i += 2) (i ? ctx.lineTo(X(p[i]), Z(p[i + 1])) : ctx.moveTo(X(p[i]), Z(p[i + 1])));
      ctx.stroke();
    };
    polyline(this.palateLine, '#aab4c0', 2.2);
    polyline(this.jawLine, '#d8cfbd', 1.8);
    if (this.target) segs(this.target, this.targetN, '#4aa3ff', 1.6, [5, 4]);
    if (this.ghostVisible) segs(this.ghostSegs, this.ghostN, '#b28cff', 1.8, [6, 4]);
    segs(this.tongueSegs, this.tongueN, '#ef7b86', 2.4);
    for (const o of this.overlays) o(ctx, X, Z, s);
    if (this.ghostVisible && this.ghostCoils) { // the template's coils: hollow violet circles
      ctx.strokeStyle = '#b28cff'; ctx.lineWidth = 1.4;
      for (const c of this.ghostCoils.sensors) {
        if (c.status > 1 || this.ghostSkip.has(c.name)) continue;
        ctx.beginPath(); ctx.arc(X(c.pos[0]), Z(c.pos[2]), 4.5, 0, Math.PI * 2); ctx.stroke();
      }
    }

    // lips: a soft shape at each lip coil
    if (coils && this.sensors) {
      for (const si of this.sensors) {
        if (si.group !== 'lip' || si.index >= coils.count) continue;
        const i = si.index, x = coils.pos[i * 3], z = coils.pos[i * 3 + 2];
        if (!Number.isFinite(x) || coils.status[i] > 1) continue;
        ctx.fillStyle = 'rgba(201, 110, 120, 0.35)'; ctx.strokeStyle = '#c96e78'; ctx.lineWidth = 1.2;
        ctx.beginPath(); ctx.ellipse(X(x - 3), Z(z + (si.upper ? 2 : -2)), 7 * s, 4 * s, 0, 0, Math.PI * 2); ctx.fill(); ctx.stroke();
      }
      // coils: projected position, axis tick, name
      const placed = [];
      for (const si of this.sensors) {
        const i = si.index;
        if (i >= coils.count || si.group === 'unused') continue;
        const x = coils.pos[i * 3], z = coils.pos[i * 3 + 2];
        const bad = coils.status[i] > 1 || !Number.isFinite(x);
        if (bad) continue;
        const px = X(x), pz = Z(z);
        ctx.strokeStyle = si.color; ctx.lineWidth = 1.5;
        ctx.beginPath(); ctx.moveTo(px, pz); ctx.lineTo(px + 9 * coils.axis[i * 3], pz - 9 * coils.axis[i * 3 + 2]); ctx.stroke();
        ctx.fillStyle = si.group === 'reference' ? '#0f141a' : si.color;
        ctx.beginPath(); ctx.arc(px, pz, si.group === 'reference' ? 3 : 4, 0, Math.PI * 2); ctx.fill(); ctx.stroke();
        ctx.fillStyle = si.group === 'reference' ? '#7d8896' : '#d3dae3';
        // coils that project onto nearly the same point (left and right ear references) would
        // print their names on top of each other: move a label down until it is free
        const lw = ctx.measureText(si.name).width;
        let ly = pz - 6;
        for (let k = 0; k < 4 && placed.some((b) => px + 6 < b.x1 && px + 6 + lw > b.x0 && ly - 10 < b.y1 && ly > b.y0); k++) ly += 12;
        placed.push({ x0: px + 6, x1: px + 6 + lw, y0: ly - 10, y1: ly });
        ctx.fillText(si.name, px + 6, ly);
      }
    }
    // legend
    const items = [];
    if (this.tongueN) items.push(['tongue', '#ef7b86', []]);
    if (this.ghostVisible && (this.ghostN || this.ghostCoils)) items.push(['template', '#b28cff', [6, 4]]); // beside the tongue: the legend may be cut at the right
    if (this.palateLine) items.push([`palate (${this.palateSource})`, '#aab4c0', []]);
    if (this.jawLine && this.jawLine.length >= 4) items.push(['jaw', '#d8cfbd', []]);
    if (this.target) items.push(['target', '#4aa3ff', [5, 4]]);
    // the legend lives in the panel title (HTML), where it hides no coil
    const key = items.map((i) => i[0]).join('|');
    if (this.legendEl && key !== this.legendKey) {
      this.legendKey = key;
      this.legendEl.innerHTML = items.map(([name, color, dash]) =>
        `<span class="key"><i style="border-top: 2px ${dash.length ? 'dashed' : 'solid'} ${color}"></i>${name}</span>`).join('');
    }
    this.dirty = false;
  }
}
