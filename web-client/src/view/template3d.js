// The template tongue in the 3D view (docs/biofeedback.md "The template tongue"): a ghost beside
// the live tongue — a second tongue mesh of the same topology (/api/mesh), its vertices from the
// kind-3 template mesh messages (the decoder's array is the GPU buffer's source, no copy),
// translucent violet without depth writes, drawn after the live tongue so it never hides it; its
// coils as small hollow rings facing the camera (reference and unused sensors are not drawn).
import * as THREE from 'three';

export const GHOST_COLOR = 0xb28cff;

export class Template3D {
  constructor(scene3d) {
    this.view = scene3d;
    this.group = new THREE.Group();
    this.group.visible = false;
    scene3d.scene.add(this.group);
    this.mesh = null; this.attr = null;
    this.material = new THREE.MeshStandardMaterial({ color: GHOST_COLOR, emissive: 0x3a2270, roughness: 0.6, metalness: 0,
      transparent: true, opacity: 0.42, depthWrite: false, side: THREE.DoubleSide });
    this.ringMaterial = new THREE.SpriteMaterial({ map: ringTexture(), color: GHOST_COLOR, transparent: true, depthTest: false, depthWrite: false });
    this.rings = new Map(); // sensor name → Sprite
    this.skip = new Set();  // reference / unused sensor names
    this.hasMesh = false;
  }

  // the live tongue's topology and the template decoder's Float32Array (updated in place)
  setTopology(topology, positions) {
    if (this.mesh) { this.group.remove(this.mesh); this.mesh.geometry.dispose(); this.mesh = null; this.attr = null; }
    this.hasMesh = false;
    if (!topology || !positions || positions.length !== topology.tongue.vertices.length) return;
    const g = new THREE.BufferGeometry();
    this.attr = new THREE.BufferAttribute(positions, 3).setUsage(THREE.DynamicDrawUsage);
    g.setAttribute('position', this.attr);
    g.setIndex(new THREE.BufferAttribute(topology.tongue.triangles, 1));
    this.mesh = new THREE.Mesh(g, this.material);
    this.mesh.renderOrder = 4; // after the opaque tongue, jaw and the see-through palate (1)
    this.mesh.visible = false;  // until the first template mesh message
    this.group.add(this.mesh);
    this.view.dirty = true;
  }

  setSensors(info) {
    for (const r of this.rings.values()) this.group.remove(r);
    this.rings.clear();
    this.skip = new Set(info.filter((s) => s.group === 'reference' || s.group === 'unused').map((s) => s.name));
  }

  meshChanged() {
    if (!this.mesh) return;
    this.attr.needsUpdate = true;
    this.mesh.geometry.computeVertexNormals();
    this.mesh.geometry.computeBoundingSphere();
    this.mesh.visible = this.hasMesh = true;
    if (this.group.visible) this.view.dirty = true;
  }

  // sample: a parsed `template` message (sensors by name)
  setCoils(sample) {
    for (const s of sample.sensors) {
      if (this.skip.has(s.name)) continue;
      let r = this.rings.get(s.name);
      if (!r) { r = new THREE.Sprite(this.ringMaterial); r.scale.setScalar(4.5); r.renderOrder = 6; this.group.add(r); this.rings.set(s.name, r); }
      r.visible = s.status <= 1;
      if (r.visible) r.position.set(s.pos[0], s.pos[1], s.pos[2]);
    }
    if (this.group.visible) this.view.dirty = true;
  }

  setVisible(on) {
    if (this.group.visible === on) return;
    this.group.visible = on;
    this.view.dirty = true;
  }

  // for the probe: what is drawn
  info() {
    return { visible: this.group.visible, meshVisible: this.group.visible && Boolean(this.mesh?.visible),
      rings: this.group.visible ? [...this.rings.values()].filter((r) => r.visible).length : 0 };
  }
}

// a white ring on transparent (tinted by the material): the hollow coil marker
function ringTexture() {
  const c = document.createElement('canvas');
  c.width = c.height = 64;
  const g = c.getContext('2d');
  g.strokeStyle = '#ffffff'; g.lineWidth = 9;
  g.beginPath(); g.arc(32, 32, 26, 0, Math.PI * 2); g.stroke();
  const t = new THREE.CanvasTexture(c);
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}
