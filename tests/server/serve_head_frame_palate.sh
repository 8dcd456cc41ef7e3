#!/bin/bash
# A session's own head frame and palate reach the viewer: a simulated bite-plate sweep gives
# HEADFRAME.json (`emalive biteplate`), a palate-trace sweep PALATE.json (`emalive palate
# --head-frame`), and `serve` with pipeline.head_frame and pipeline.palate serves that contour in
# /api/mesh. Usage: serve_head_frame_palate.sh EMALIVE
set -u
source "$(dirname "$0")/serve_port.sh"
emalive=$1
work=$(mktemp -d); pid=""; trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; rm -rf "$work"' EXIT
"$emalive" simulate "$work/bite" --seconds 5 --seed 3 --kind biteplate >/dev/null 2>&1 || { echo "simulate biteplate failed"; exit 1; }
"$emalive" biteplate "$work/bite/0001.amp" --out "$work/headframe.json" || { echo "biteplate failed"; exit 1; }
"$emalive" simulate "$work/trace" --seconds 8 --seed 4 --kind palate >/dev/null 2>&1 || { echo "simulate palate failed"; exit 1; }
"$emalive" palate "$work/trace/0001.amp" --sensor 1 --head-frame "$work/headframe.json" --out "$work/palate.json" ||
  { echo "palate failed"; exit 1; }
cat >"$work/config.json" <<JSON
{"pipeline": {"head_frame": "$work/headframe.json", "palate": "$work/palate.json"}, "http": {"port": 0}}
JSON
"$emalive" serve --config "$work/config.json" >"$work/log" 2>&1 &
pid=$!
waitForServePort "$work/log"
/usr/bin/python3 - "$port" "$work/palate.json" <<'PY' || exit 1
import json, sys, urllib.request
mesh = json.load(urllib.request.urlopen("http://127.0.0.1:%s/api/mesh" % sys.argv[1], timeout=10))
want = json.load(open(sys.argv[2]))["points_mm"]
got = mesh["palate_contour"]
assert len(want) > 10, "palate.json has only %d points" % len(want)
assert len(got) == len(want), "served %d contour points, the file has %d" % (len(got), len(want))
worst = max(abs(a - b) for p, q in zip(got, want) for a, b in zip(p, q))
assert worst < 1e-6, "served contour differs from the file by %g mm" % worst
print("served palate contour: %d points, identical to palate.json" % len(got))
PY
kill -TERM "$pid"; wait "$pid"; rc=$?; pid=""
[ "$rc" -eq 0 ] || { echo "serve exited with $rc"; cat "$work/log"; exit 1; }
# A missing file is a clear start-up error naming the key.
echo '{"pipeline": {"palate": "/nonexistent/palate.json"}, "http": {"port": 0}}' >"$work/bad.json"
"$emalive" serve --config "$work/bad.json" >"$work/bad.log" 2>&1; rc=$?
[ "$rc" -ne 0 ] && grep -q "pipeline.palate" "$work/bad.log" || { echo "missing palate file: rc $rc"; cat "$work/bad.log"; exit 1; }
echo "ok"
