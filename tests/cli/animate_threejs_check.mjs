// Loads an animated .glb written by `emalive animate` with three.js's own GLTFLoader (no DOM:
// GLTFLoader.parse on an ArrayBuffer) and prints one JSON object: the scene's name, every mesh's
// vertex count and morph target count, the animation's name, duration and tracks, the mean
// target's influence, and every tongue vertex position (glTF metres, flattened x y z ..., morph
// targets applied on the CPU as three.js's shader does) at the time of frame FRAME after the
// AnimationMixer has set the influences.
// Usage: node animate_threejs_check.mjs THREE_DIR FILE.glb FRAME TIME_S
import fs from 'fs';
import path from 'path';
import { pathToFileURL } from 'url';

const [threeDir, file, frameText, timeText] = process.argv.slice(2);
const base = path.join(threeDir, 'node_modules', 'three');
const THREE = await import(pathToFileURL(path.join(base, 'build', 'three.module.js')).href);
const { GLTFLoader } = await import(pathToFileURL(path.join(base, 'examples', 'jsm', 'loaders', 'GLTFLoader.js')).href);

const bytes = fs.readFileSync(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));

const out = { scene: gltf.scene.name, meshes: {}, animations: [] };
const meshes = {};
gltf.scene.traverse((o) => {
  if (!o.isMesh) return;
  meshes[o.name] = o;
  const g = o.geometry;
  out.meshes[o.name] = {
    vertices: g.attributes.position.count,
    normals: g.attributes.normal ? g.attributes.normal.count : 0,
    triangles: g.index ? g.index.count / 3 : 0,
    morph_targets: g.morphAttributes.position ? g.morphAttributes.position.length : 0,
    morph_normals: g.morphAttributes.normal ? g.morphAttributes.normal.length : 0,
  };
});
for (const clip of gltf.animations)
  out.animations.push({ name: clip.name, duration: clip.duration, tracks: clip.tracks.map((t) => t.name) });

// Play the clip to the frame's time and apply the morph targets as three.js's shader would.
const tongue = meshes.tongue;
const mixer = new THREE.AnimationMixer(gltf.scene);
mixer.clipAction(gltf.animations[0]).play();
mixer.setTime(Number(timeText));
const g = tongue.geometry;
const w = tongue.morphTargetInfluences;
const vertices = [];
for (let i = 0; i < g.attributes.position.count; ++i) {
  const p = [g.attributes.position.getX(i), g.attributes.position.getY(i), g.attributes.position.getZ(i)];
  for (let t = 0; t < w.length; ++t) {
    if (w[t] === 0) continue;
    const d = g.morphAttributes.position[t];
    p[0] += w[t] * d.getX(i);
    p[1] += w[t] * d.getY(i);
    p[2] += w[t] * d.getZ(i);
  }
  vertices.push(...p);
}
out.frame = Number(frameText);
out.influence_of_mean = w[0];
out.tongue_vertices = vertices;
out.relative = g.morphTargetsRelative;
const jaw = meshes.mandible;
if (jaw) {
  jaw.updateMatrixWorld(true);
  out.mandible_position = jaw.position.toArray();
  out.mandible_quaternion = jaw.quaternion.toArray();
}
console.log(JSON.stringify(out));
