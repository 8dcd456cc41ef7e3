#!/usr/bin/env bash
# The glTF figures of docs/animate.md, measured: for simulated sessions of 10 s, 60 s and 5 min
# (`emalive simulate --seed 7`), `emalive animate` to .glb with the default rig (collision on);
# prints per session the frames, the basis size K, the worst vertex error, the file size, the
# animate wall time and peak RSS, three.js's load (GLTFLoader.parse + one AnimationMixer.setTime,
# node) and Blender's import (`import_scene.gltf`, blender --background), each timed by itself.
#   bench/bench_animate_import.sh [--build DIR] [--seconds "10 60 300"] [ANIMATE OPTIONS...]
# Needs the release build, the viewer's node_modules (three) and, for the Blender column, blender.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/release seconds="10 60 300"
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    *) break ;;
  esac
done
emalive=$build/server/cli/emalive
[ -x "$emalive" ] || { echo "bench_animate_import: build $emalive first" >&2; exit 1; }
[ -d web-client/node_modules/three ] || { echo "bench_animate_import: run web-client/scripts/build.sh first (three)" >&2; exit 1; }
work=$(mktemp -d /tmp/emalive-animate-bench-XXXXXX)
trap 'rm -rf "$work"' EXIT
cat >"$work/load.mjs" <<'JS'
import fs from 'fs';
import path from 'path';
import { pathToFileURL } from 'url';
const [threeDir, file] = process.argv.slice(2);
const base = path.join(threeDir, 'node_modules', 'three');
const THREE = await import(pathToFileURL(path.join(base, 'build', 'three.module.js')).href);
const { GLTFLoader } = await import(pathToFileURL(path.join(base, 'examples', 'jsm', 'loaders', 'GLTFLoader.js')).href);
const bytes = fs.readFileSync(file);
const t0 = performance.now();
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
const mixer = new THREE.AnimationMixer(gltf.scene);
mixer.clipAction(gltf.animations[0]).play();
mixer.setTime(gltf.animations[0].duration / 2);
console.log((performance.now() - t0).toFixed(0));
JS
cat >"$work/blender_import.py" <<'PY'
import sys, time
import bpy, numpy
if "bool" not in numpy.__dict__:
    numpy.bool = bool  # Blender 3.4's importer and numpy 1.24 (see tests/cli/animate_blender_check.py)
path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
t0 = time.perf_counter()
bpy.ops.import_scene.gltf(filepath=path)
print("IMPORT_S %.2f" % (time.perf_counter() - t0))
PY
printf '%-8s %7s %5s %12s %9s %10s %9s %10s %10s\n' session frames K worst_mm glb_MB animate_s rss_MB three_ms blender_s
for s in $seconds; do
  "$emalive" simulate "$work/s$s" --seconds "$s" --seed 7 >/dev/null
  /usr/bin/time -f '%e %M' -o "$work/time" "$emalive" animate "$work/s$s/0001.truth.pos" "$work/s$s/out.glb" "$@" \
    >"$work/animate.log" 2>&1 || { cat "$work/animate.log" >&2; exit 1; }
  basis=$(grep 'morph basis' "$work/animate.log" | head -1)
  k=$(sed -E 's/.*mean \+ ([0-9]+) components.*/\1/' <<<"$basis")
  err=$(sed -E 's/.*worst vertex error ([0-9.]+) mm.*/\1/' <<<"$basis")
  frames=$(grep -oE '[0-9]+ frames' "$work/animate.log" | head -1 | cut -d' ' -f1)
  read -r wall rss <"$work/time"
  size=$(stat -c %s "$work/s$s/out.glb")
  three=$(node "$work/load.mjs" "$PWD/web-client" "$work/s$s/out.glb")
  blender_s=-
  if command -v blender >/dev/null; then
    blender_s=$(blender -b --factory-startup --python "$work/blender_import.py" -- "$work/s$s/out.glb" 2>/dev/null |
      sed -n 's/^IMPORT_S //p')
  fi
  printf '%-8s %7s %5s %12s %9.1f %10s %9.0f %10s %10s\n' "${s}s" "${frames:-?}" "$k" "$err" \
    "$(awk -v b="$size" 'BEGIN { print b / 1e6 }')" "$wall" "$(awk -v k="$rss" 'BEGIN { print k / 1024 }')" "$three" "${blender_s:-?}"
done
