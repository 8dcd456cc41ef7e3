// The 3D view: deforming tongue (the decoder's vertex array is the GPU buffer's source, no copy),
// rigid jaw, palate/maxilla with a transparency toggle, oriented sensor markers with fading
// trails, orbit camera with presets. Head frame: x anterior, y left, z up (three.js's camera up
// is set to +z). Renders only when something changed (SwiftShader has no GPU to spare).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DRenderer, CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';

const TRAIL = 90; // points per trail (1.5 s at 60 Hz)
const BG = new THREE.Color('#0f141a');

// {ok, renderer, software}: software = a CPU rasteriser (SwiftShader, llvmpipe), where every
// pixel costs main-machine CPU: the view then renders at a lower resolution and rate.
export function probeWebgl() {
  try {
    const c = document.createElement('canvas');
    const gl = c.getContext('webgl2') || c.getContext('webgl');
    if (!gl) return { ok: false, renderer: '', software: false };
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    const renderer = String(ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER));
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return { ok: true, renderer, software: /swiftshader|llvmpipe|software|softpipe/i.test(renderer) };
  } catch { return { ok: false, renderer: '', software: false }; }
}

export class Scene3D {
  constructor(container, { software = false } = {}) {
    this.container = container;
    this.software = software;
    this.minIntervalMs = software ? 100 : 0; // software rasteriser: ≤ 10 renders/s to start (adapted by the app), half resolution
    this.lastRender = -Infinity;
    this.renderer = new THREE.WebGLRenderer({ antialias: !software, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(software ? 0.5 : Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(BG);
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    Object.assign(this.labels.domElement.style, { position: 'absolute', top: '0', left: '0', pointerEvents: 'none' });
    container.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(35, 1, 1, 2000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => { this.dirty = true; });
    this.center = new THREE.Vector3(-35, 0, -8);
    this.setPreset('oblique');

    this.scene.add(new THREE.HemisphereLight(0xdfe8f0, 0x2a2320, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 1.8); key.position.set(80, -120, 160); this.scene.add(key);
    const rim = new THREE.DirectionalLight(0x9fb8ff, 0.6); rim.position.set(-150, 80, 40); this.scene.add(rim);
    this.scene.add(makeGrid());
    const axes = new THREE.AxesHelper(12); axes.material.depthTest = false; axes.renderOrder = 2; this.scene.add(axes);

    this.tongue = null; this.jaw = null; this.palate = null;
    this.markers = []; this.trails = []; this.labelObjs = [];
    this.showTrails = true; this.showLabels = true; this.palateSeeThrough = true;
    this.dirty = true;
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, true);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  setPreset(name) {
    const c = this.center, d = this.viewDistance || 230;
    const dir = { front: [1, 0, 0.08], side: [0, -1, 0.05], top: [-0.02, 0, 1], oblique: [0.55, -0.8, 0.45] }[name] || [0.55, -0.8, 0.45];
    const v = new THREE.Vector3(...dir).normalize().multiplyScalar(d);
    this.camera.position.copy(c).add(v);
    this.controls.target.copy(c);
    this.controls.update();
    this.dirty = true;
  }

  // topology: parsed /api/mesh; tonguePositions: the decoder's Float32Array (shared, updated in place)
  setTopology(topology, tonguePositions) {
    for (const o of [this.tongue, this.jaw, this.palate]) if (o) { this.scene.remove(o); o.geometry.dispose(); }
    this.tongue = this.jaw = this.palate = null;
    if (!topology) return;
    const t = topology.tongue;
    const positions = tonguePositions && tonguePositions.length === t.vertices.length ? tonguePositions : Float32Array.from(t.vertices);
    const g = new THREE.BufferGeometry();
    this.tongueAttr = new THREE.BufferAttribute(positions, 3).setUsage(THREE.DynamicDrawUsage);
    g.setAttribute('position', this.tongueAttr);
    g.setIndex(new THREE.BufferAttribute(t.triangles, 1));
    g.computeVertexNormals();
    this.tongue = new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color: 0xd9737d, roughness: 0.55, metalness: 0.0, side: THREE.DoubleSide }));
    this.scene.add(this.tongue);
    if (topology.jaw && topology.jaw.triangles.length) {
      const jg = new THREE.BufferGeometry();
      jg.setAttribute('position', new THREE.BufferAttribute(topology.jaw.vertices, 3));
      jg.setIndex(new THREE.BufferAttribute(topology.jaw.triangles, 1));
      jg.computeVertexNormals();
      this.jaw = new THREE.Mesh(jg, new THREE.MeshStandardMaterial({ color: 0xd8cfbd, roughness: 0.7, side: THREE.DoubleSide }));
      this.jaw.matrixAutoUpdate = false;
      this.scene.add(this.jaw);
    }
    if (topology.palate && topology.palate.triangles.length) {
      const pg = new THREE.BufferGeometry();
      pg.setAttribute('position', new THREE.BufferAttribute(topology.palate.vertices, 3));
      pg.setIndex(new THREE.BufferAttribute(topology.palate.triangles, 1));
      pg.computeVertexNormals();
      this.palate = new THREE.Mesh(pg, new THREE.MeshStandardMaterial({ color: 0xaab4c0, roughness: 0.6, side: THREE.DoubleSide }));
      this.palate.renderOrder = 1;
      this.scene.add(this.palate);
      this.setPalateSeeThrough(this.palateSeeThrough);
    }
    // frame the camera on the tongue, far enough back to see the jaw and palate whole
    g.computeBoundingBox();
    g.boundingBox.getCenter(this.center);
    this.center.y = 0;
    const all = g.boundingBox.clone();
    for (const o of [this.jaw, this.palate]) if (o) { o.geometry.computeBoundingBox(); all.union(o.geometry.boundingBox); }
    const sphere = all.getBoundingSphere(new THREE.Sphere());
    const radius = sphere.radius;
    this.center.set((this.center.x + sphere.center.x) / 2, 0, (this.center.z + sphere.center.z) / 2); // between tongue and whole
    const halfFov = THREE.MathUtils.degToRad(this.camera.fov / 2);
    const tanHalf = Math.tan(halfFov) * Math.min(1, this.camera.aspect); // the narrower of the two fields of view
    this.viewDistance = Math.max(150, Math.min(600, 1.3 * radius / tanHalf)); // 1.3: perspective enlarges the near side
    this.setPreset('oblique');
    this.dirty = true;
  }

  setSensors(info) {
    // CSS2DRenderer keeps a label's element when only its parent group leaves the scene: drop
    // them here, or every new session (reconnect) would add a second set of labels.
    for (const m of this.markers) { this.scene.remove(m); m.userData.label?.element.remove(); }
    for (const t of this.trails) { this.scene.remove(t.line); t.line.geometry.dispose(); }
    this.markers = []; this.trails = []; this.framedOnCoils = false;
    const cone = new THREE.ConeGeometry(1.1, 4.5, 14); cone.translate(0, 2.25, 0);
    const ball = new THREE.SphereGeometry(1.3, 16, 12);
    for (const s of info) {
      const color = new THREE.Color(s.color);
      const g = new THREE.Group();
      const mat = new THREE.MeshStandardMaterial({ color, roughness: 0.4, emissive: color, emissiveIntensity: 0.25 });
      g.add(new THREE.Mesh(ball, mat));
      const arrow = new THREE.Mesh(cone, mat); g.add(arrow);
      g.userData.arrow = arrow;
      g.visible = false;
      const el = document.createElement('div'); el.className = 'label3d'; el.textContent = s.name; el.style.color = s.color;
      const label = new CSS2DObject(el); g.add(label); g.userData.label = label;
      this.scene.add(g); this.markers.push(g);
      const tg = new THREE.BufferGeometry();
      const pos = new Float32Array(TRAIL * 3), col = new Float32Array(TRAIL * 3);
      tg.setAttribute('position', new THREE.BufferAttribute(pos, 3).setUsage(THREE.DynamicDrawUsage));
      tg.setAttribute('color', new THREE.BufferAttribute(col, 3));
      tg.setDrawRange(0, 0);
      for (let k = 0; k < TRAIL; k++) { // fade from background (oldest) to the sensor colour (newest)
        const f = (k + 1) / TRAIL, c = BG.clone().lerp(color, f * f);
        col.set([c.r, c.g, c.b], k * 3);
      }
      const line = new THREE.Line(tg, new THREE.LineBasicMaterial({ vertexColors: true }));
      line.frustumCulled = false;
      this.scene.add(line);
      this.trails.push({ line, pos, n: 0, skip: s.group === 'reference' || s.group === 'unused' });
      g.userData.unused = s.group === 'unused';
      g.userData.reference = s.group === 'reference';
    }
    this.dirty = true;
  }

  setPalateSeeThrough(on) {
    this.palateSeeThrough = on;
    if (this.palate) {
      const m = this.palate.material;
      m.transparent = on; m.opacity = on ? 0.28 : 1; m.depthWrite = !on; m.needsUpdate = true;
    }
    this.dirty = true;
  }
  setTrails(on) { this.showTrails = on; for (const t of this.trails) t.line.visible = on && !t.skip; this.dirty = true; }
  setLabels(on) { this.showLabels = on; this.labels.domElement.style.display = on ? '' : 'none'; this.dirty = true; }
  clearTrails() { for (const t of this.trails) { t.n = 0; t.line.geometry.setDrawRange(0, 0); } this.dirty = true; }

  tongueChanged() {
    if (!this.tongue) return;
    this.tongueAttr.needsUpdate = true;
    this.tongue.geometry.computeVertexNormals();
    this.tongue.geometry.computeBoundingSphere();
    this.dirty = true;
  }
  setJaw(m) {
    if (!this.jaw) return;
    this.jaw.matrix.set(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11], 0, 0, 0, 1);
    this.jaw.matrixWorldNeedsUpdate = true;
    this.dirty = true;
  }

  // coils: CoilFrame (pos, axis, status per sensor)
  setCoils(coils) {
    const up = new THREE.Vector3(0, 1, 0), ax = new THREE.Vector3();
    const n = Math.min(coils.count, this.markers.length);
    for (let i = 0; i < n; i++) {
      const g = this.markers[i];
      const x = coils.pos[i * 3], y = coils.pos[i * 3 + 1], z = coils.pos[i * 3 + 2];
      const ok = coils.status[i] <= 1 && Number.isFinite(x);
      g.visible = ok && !g.userData.unused;
      if (!ok) continue;
      g.position.set(x, y, z);
      ax.set(coils.axis[i * 3], coils.axis[i * 3 + 1], coils.axis[i * 3 + 2]);
      if (ax.lengthSq() > 0.5) g.quaternion.setFromUnitVectors(up, ax.normalize());
      const t = this.trails[i];
      if (t.skip) continue;
      if (t.n === TRAIL) t.pos.copyWithin(0, 3); else t.n++;
      t.pos[(t.n - 1) * 3] = x; t.pos[(t.n - 1) * 3 + 1] = y; t.pos[(t.n - 1) * 3 + 2] = z;
      // colours run oldest→newest over the last n points: shift the draw range to the colour end
      const geo = t.line.geometry;
      geo.attributes.position.needsUpdate = true;
      geo.setDrawRange(0, t.n);
    }
    if (!this.tongue && !this.framedOnCoils) this.frameOnCoils(coils);
    this.dirty = true;
  }

  // Without a rig, centre the camera on the articulator coils of the first frame.
  frameOnCoils(coils) {
    const box = new THREE.Box3();
    let n = 0;
    for (let i = 0; i < Math.min(coils.count, this.markers.length); i++) {
      const g = this.markers[i];
      if (g.visible && !g.userData.reference) { box.expandByPoint(g.position); n++; }
    }
    if (n < 3) return; // wait for a frame with enough articulator coils
    box.getCenter(this.center);
    this.framedOnCoils = true;
    this.setPreset('oblique');
  }

  // the WebGL renderer string of this view's context (e.g. SwiftShader), for reports
  rendererName() {
    const gl = this.renderer.getContext();
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    return String(ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER));
  }

  render(force = false) {
    if (!this.dirty && !force) return false;
    const now = performance.now();
    if (!force && now - this.lastRender < this.minIntervalMs) return false;
    this.lastRender = now;
    this.renderer.render(this.scene, this.camera);
    if (this.showLabels) this.labels.render(this.scene, this.camera);
    this.dirty = false;
    return true;
  }
}

function makeGrid() {
  // 10 mm grid in the occlusal plane (z = 0), behind and below the articulators
  const g = new THREE.GridHelper(200, 20, 0x2b3644, 0x1c242e);
  g.rotation.x = Math.PI / 2; // GridHelper lies in xz; ours must lie in xy
  g.position.set(-40, 0, -45);
  return g;
}
