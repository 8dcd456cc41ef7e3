#!/bin/bash
# `serve` with a rig file (config key `rig`): the rig of config/rigs/mngu0.json is loaded,
# named in hello, its topology served at /api/mesh, and the mesh stream moves it. A missing
# rig file stops serve with an error naming it.
# Usage: serve_rig_file.sh EMALIVE RIG.json
set -u
source "$(dirname "$0")/serve_port.sh"
emalive=$1; rig=$2
work=$(mktemp -d); srv=""
trap '[ -n "$srv" ] && kill "$srv" 2>/dev/null; rm -rf "$work"' EXIT
printf '{"rig": "%s"}\n' "$rig" > "$work/serve.json"
"$emalive" serve --config "$work/serve.json" --port 0 >"$work/log" 2>&1 &
srv=$!
waitForServePort "$work/log"
/usr/bin/python3 - "$port" <<'PY' || { cat "$work/log"; exit 1; }
import json, sys, urllib.request
port = int(sys.argv[1])
hello = json.load(urllib.request.urlopen("http://127.0.0.1:%d/api/session" % port, timeout=10))
mesh = json.load(urllib.request.urlopen("http://127.0.0.1:%d/api/mesh" % port, timeout=10))
assert hello["rig"]["name"] == "mngu0", hello["rig"]
assert "mesh" in hello["streams"], hello["streams"]
n = len(mesh["tongue"]["vertices"]) // 3
assert n == hello["rig"]["tongue_vertices"] and n > 1000, (n, hello["rig"])
assert len(mesh["jaw"]["vertices"]) // 3 == hello["rig"]["jaw_vertices"] > 1000
assert len(mesh["palate"]["triangles"]) > 1000
print("rig file loaded: %s, %d tongue vertices" % (hello["rig"]["name"], n))
PY
kill -TERM "$srv"; wait "$srv"; rc=$?; srv=""
[ "$rc" -eq 0 ] || { echo "serve exited with $rc"; cat "$work/log"; exit 1; }
printf '{"rig": "%s"}\n' "$work/no-such-rig.json" > "$work/bad.json"
if "$emalive" serve --config "$work/bad.json" --port 0 >"$work/bad.log" 2>&1; then
  echo "serve started with a missing rig file"; exit 1
fi
grep -q "no-such-rig.json" "$work/bad.log" || { echo "the error does not name the rig file:"; cat "$work/bad.log"; exit 1; }
echo ok
