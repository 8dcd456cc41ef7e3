#!/bin/bash
# Integration: `emalive serve --source replay:FILE` streaming poses as solved (autokal) gives
# the same coil poses as `emalive solve FILE` on the same file, frame by frame.
# Usage: serve_equals_solve.sh EMALIVE CLIENT.py AMP_FILE
set -u
source "$(dirname "$0")/serve_port.sh"
emalive=$1; client=$2; amp=$3
[ -f "$amp" ] || { echo "reference data $amp not found; skipping"; exit 77; }
/usr/bin/python3 -c 'import websockets' 2>/dev/null || { echo "python3-websockets missing; skipping"; exit 77; }
work=$(mktemp -d); srv=""
trap '[ -n "$srv" ] && kill "$srv" 2>/dev/null; rm -rf "$work"' EXIT
"$emalive" solve "$amp" "$work/solved.pos" >/dev/null || exit 1
# Slow replay (0.25x) so that the client is connected long before the end of the 250 samples.
cat >"$work/serve.json" <<JSON
{"source": "replay:$amp?speed=0.25", "pipeline": {"coordinates": "autokal"}, "http": {"port": 0}}
JSON
"$emalive" serve --config "$work/serve.json" >"$work/log" 2>&1 &
srv=$!
waitForServePort "$work/log"
/usr/bin/python3 "$client" --url "ws://127.0.0.1:$port/" --frames 150 --quiet --check-order --csv "$work/served.csv" || exit 1
kill -TERM "$srv"; wait "$srv"; srv=""
/usr/bin/python3 - "$work/solved.pos" "$work/served.csv" <<'PY' || exit 1
import csv, math, struct, sys
raw = open(sys.argv[1], "rb").read()
n = len(raw) // (12 * 7 * 4)
pos = [struct.unpack_from("<84f", raw, 336 * i) for i in range(n)]
status_of = {1.0: "ok", 2.0: "recovered", 3.0: "recovered", 0.0: "failed", -1.0: "missing"}
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == 150, len(rows)
names = [k[:-2] for k in rows[0] if k.endswith("_x")]
checked = 0
for r in rows:
    seq = int(r["seq"])
    rec = pos[seq]
    for c, name in enumerate(names):
        x, y, z, phi, theta, rms, extra = rec[7 * c: 7 * c + 7]
        want = status_of.get(extra, "?")
        assert r[name + "_status"] == want, "seq %d %s: status %s, solve says %s" % (seq, name, r[name + "_status"], want)
        if want in ("ok", "recovered"):
            got = [float(r[name + k]) for k in ("_x", "_y", "_z")]
            for g, w in zip(got, (x, y, z)):
                assert abs(g - w) <= 1e-4 * max(1.0, abs(w)), "seq %d %s: pos %r vs solve %r" % (seq, name, got, (x, y, z))
            ax = [float(r[name + k]) for k in ("_ux", "_uy", "_uz")]
            ph, th = math.radians(phi), math.radians(theta)
            wa = (math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph), math.sin(th))
            assert max(abs(a - b) for a, b in zip(ax, wa)) < 1e-4, "seq %d %s: axis %r vs %r" % (seq, name, ax, wa)
            checked += 1
print("served poses equal emalive solve's: %d sensor samples over seq %s..%s" % (checked, rows[0]["seq"], rows[-1]["seq"]))
assert checked > 0
PY
echo ok
