// Loads a BVH file with three.js's own BVHLoader and prints, for one frame, every joint that has an
// End Site: name, world position and the unit direction towards its End Site (the coil axis).
// Usage: node threejs_bvh_check.mjs THREE_DIR FILE FRAME   (THREE_DIR holds node_modules/three)
import fs from 'fs';
import path from 'path';
import { pathToFileURL } from 'url';

const [threeDir, file, frameText] = process.argv.slice(2);
const base = path.join(threeDir, 'node_modules', 'three');
const THREE = await import(pathToFileURL(path.join(base, 'build', 'three.module.js')).href);
const { BVHLoader } = await import(pathToFileURL(path.join(base, 'examples', 'jsm', 'loaders', 'BVHLoader.js')).href);

const text = fs.readFileSync(file, 'utf8');
const result = new BVHLoader().parse(text);
const bones = result.skeleton.bones;
const frameTime = parseFloat(text.match(/Frame Time:\s*(\S+)/)[1]);
const mixer = new THREE.AnimationMixer(bones[0]);
mixer.clipAction(result.clip).play();
mixer.setTime(Number(frameText) * frameTime);
bones[0].updateMatrixWorld(true);
for (const b of bones) {
  const end = b.children.find((c) => c.name === 'ENDSITE');
  if (!end) continue;
  const p = new THREE.Vector3().setFromMatrixPosition(b.matrixWorld);
  const e = new THREE.Vector3().setFromMatrixPosition(end.matrixWorld).sub(p).normalize();
  console.log([b.name, p.x, p.y, p.z, e.x, e.y, e.z].join(' '));
}
