#!/bin/bash
# `emalive animate` .glb outputs through the Khronos glTF validator (gltf-validator from
# web-client/node_modules, the viewer's devDependencies; npm ci installs it): 0 errors and
# 0 warnings on a .pos and an .amp session, at the default and at the full rate, and on a
# session without a jaw coil (static mandible). Skips (77) without node or the package.
# Usage: animate_gltf_validate.sh EMALIVE WEB_CLIENT_DIR VALIDATE_SCRIPT.mjs
set -euo pipefail
emalive=$1
web=${EMALIVE_THREE_DIR:-$2}
script=$3
if ! command -v node >/dev/null 2>&1; then
  echo "SKIP: no node on PATH (Debian package 'nodejs')"
  exit 77
fi
if [ ! -f "$web/node_modules/gltf-validator/package.json" ]; then
  echo "SKIP: no $web/node_modules/gltf-validator (run 'npm ci' in web-client/, or set EMALIVE_THREE_DIR)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$emalive" simulate "$tmp/s" --seconds 2 --seed 5 >/dev/null
"$emalive" simulate "$tmp/g" --seconds 1 --layout ag501-greek >/dev/null
"$emalive" animate "$tmp/s/0001.truth.pos" "$tmp/pos.glb" 2>/dev/null
"$emalive" animate "$tmp/s/0001.amp" "$tmp/amp_all.glb" --rate 0 2>/dev/null
"$emalive" animate "$tmp/g/0001.truth.pos" "$tmp/nojaw.glb" --map T1=TT,T2=TD,T3=TB,jaw=- 2>/dev/null
node "$script" "$web" "$tmp/pos.glb" "$tmp/amp_all.glb" "$tmp/nojaw.glb"
