// Targets in the 3D view, in the head frame like the coils (x anterior, y left, z up, mm):
// a sphere of radius_mm at the centre (a path target's centre moves with each scored frame's
// centre_mm), a faint outer_mm shell, an oscillating path's from → to line, a contour target's
// segments in the y = 0 plane. Colour by score (grey inactive); a hit pulses the sphere and a ring.
import * as THREE from 'three';
import { scoreColorHex } from './target_style.js';

export class Targets3D {
  constructor(scene3d) {
    this.view = scene3d;
    this.group = new THREE.Group();
    this.group.renderOrder = 3;
    scene3d.scene.add(this.group);
    this.items = new Map();
    this.unit = new THREE.SphereGeometry(1, 24, 16);
    this.ringGeo = new THREE.TorusGeometry(1, 0.04, 8, 48);
    this.setKey = null;
  }

  // rebuild the objects when the set changes
  setSet(set, key) {
    if (key === this.setKey) return;
    this.setKey = key;
    for (const it of this.items.values()) { this.group.remove(it.root); it.dispose(); }
    this.items.clear();
    for (const t of set?.targets || []) this.items.set(t.name, this.make(t));
    this.view.dirty = true;
  }

  make(t) {
    const root = new THREE.Group();
    const disposables = [];
    // drawn over the tongue (no depth test): a target inside or behind the tongue must stay visible
    const mat = (o) => { const m = new THREE.MeshStandardMaterial({ transparent: true, depthWrite: false, depthTest: false, roughness: 0.5, ...o }); disposables.push(m); return m; };
    const it = { root, t, inner: null, outer: null, ring: null, dispose: () => { for (const d of disposables) d.dispose(); } };
    if (t.shape === 'contour') {
      const pts = [];
      for (let i = 0; i + 3 < t.segments.length; i += 4) pts.push(new THREE.Vector3(t.segments[i], 0, t.segments[i + 1]), new THREE.Vector3(t.segments[i + 2], 0, t.segments[i + 3]));
      const g = new THREE.BufferGeometry().setFromPoints(pts); disposables.push(g);
      const m = new THREE.LineBasicMaterial({ color: 0x6b7684, depthTest: false, transparent: true }); disposables.push(m);
      it.line = new THREE.LineSegments(g, m);
      root.add(it.line);
    } else {
      it.inner = new THREE.Mesh(this.unit, mat({ color: 0x6b7684, opacity: 0.45, emissive: 0x000000 }));
      it.inner.scale.setScalar(Math.max(0.1, t.radiusMm));
      it.outer = new THREE.Mesh(this.unit, mat({ color: 0x6b7684, opacity: 0.07, side: THREE.BackSide }));
      it.outer.scale.setScalar(Math.max(0.1, t.outerMm));
      it.ring = new THREE.Mesh(this.ringGeo, new THREE.MeshBasicMaterial({ color: 0x78ffa0, transparent: true, opacity: 0, depthWrite: false, depthTest: false }));
      disposables.push(it.ring.material);
      it.ring.rotation.x = Math.PI / 2; // in the midsagittal plane, facing the side camera
      it.ring.visible = false;
      it.mover = new THREE.Group(); it.mover.add(it.inner, it.outer, it.ring);
      root.add(it.mover);
      const c = t.center || t.path?.from;
      if (c) it.mover.position.set(c[0], c[1], c[2]); else it.mover.visible = false;
      if (t.path?.kind === 'oscillate') {
        const g = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(...t.path.from), new THREE.Vector3(...t.path.to)]); disposables.push(g);
        const m = new THREE.LineDashedMaterial({ color: 0xa0aab9, dashSize: 1.5, gapSize: 1.5, transparent: true, opacity: 0.7 }); disposables.push(m);
        const line = new THREE.Line(g, m); line.computeLineDistances(); root.add(line);
      }
    }
    root.traverse((o) => { o.renderOrder = 5; }); // after the tongue, jaw and palate
    this.group.add(root);
    return it;
  }

  // per frame: positions (centre_mm), colours (score), hit cues; returns true while a cue animates
  update(targets, now) {
    let animating = false;
    const seq = Boolean(targets.set?.sequence);
    for (const [name, it] of this.items) {
      const live = targets.byName.get(name);
      const active = live ? live.active : !seq;
      const hex = scoreColorHex(live ? live.score : NaN, active);
      const cue = targets.cue(name, now);
      if (cue > 0) animating = true;
      if (it.line) { it.line.material.color.setHex(cue > 0 ? 0x78ffa0 : hex); continue; }
      if (live?.centre) { it.mover.position.set(live.centre[0], live.centre[1], live.centre[2]); it.mover.visible = true; }
      it.inner.material.color.setHex(hex);
      it.inner.material.opacity = active ? 0.5 : 0.22;
      it.inner.material.emissive.setHex(cue > 0 ? 0x2f8a4a : 0x000000);
      it.inner.scale.setScalar(Math.max(0.1, it.t.radiusMm) * (1 + 0.35 * cue));
      it.outer.material.color.setHex(hex);
      it.ring.visible = cue > 0;
      if (cue > 0) { it.ring.material.opacity = cue; it.ring.scale.setScalar(it.t.radiusMm + (it.t.outerMm - it.t.radiusMm) * (1 - cue)); }
    }
    if (this.items.size) this.view.dirty = true; // no targets: leave a software rasteriser idle
    return animating;
  }
}
