#!/bin/bash
# Starts `emalive serve` on a free port with a recording, runs the Python example client against
# it (every seq in order at 200 Hz, then decimated), sends SIGTERM and checks the clean exit and
# the recording. Usage: serve_python_example.sh EMALIVE CLIENT.py
set -u
source "$(dirname "$0")/serve_port.sh"
emalive=$1; client=$2
if ! /usr/bin/python3 -c 'import websockets' 2>/dev/null; then
  echo "python3-websockets is not installed (scripts/setup.sh installs it); skipping"; exit 77
fi
work=$(mktemp -d); pid=""; trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; rm -rf "$work"' EXIT
# A non-loopback bind without a viewer token is refused with a message naming the token.
"$emalive" serve --bind 0.0.0.0 --port 0 >"$work/refused" 2>&1; rc=$?
[ "$rc" -ne 0 ] && grep -q "token" "$work/refused" || { echo "bind 0.0.0.0 without token: rc $rc"; cat "$work/refused"; exit 1; }
"$emalive" serve --port 0 --record "$work/rec" >"$work/log" 2>&1 &
pid=$!
waitForServePort "$work/log"
/usr/bin/python3 "$client" --url "ws://127.0.0.1:$port/" --frames 400 --quiet --check-order --csv "$work/out.csv" || exit 1
/usr/bin/python3 "$client" --url "ws://127.0.0.1:$port/" --frames 20 --rate 50 --quiet --check-order || exit 1
rows=$(($(wc -l <"$work/out.csv") - 1))
[ "$rows" -eq 400 ] || { echo "csv has $rows rows, expected 400"; exit 1; }
kill -TERM "$pid"
wait "$pid"; rc=$?
cat "$work/log"
[ "$rc" -eq 0 ] || { echo "serve exited with $rc after SIGTERM"; exit 1; }
side=$(ls "$work"/rec/*.json | head -1)
/usr/bin/python3 - "$side" "$work/log" <<'PY' || exit 1
import json, os, re, sys
side = json.load(open(sys.argv[1]))
log = open(sys.argv[2]).read()
assert side.get("complete") is True, "recording sidecar not complete: %r" % side.get("complete")
amp = sys.argv[1][:-5] + ".amp"
frames = os.path.getsize(amp) // (12 * 6 * 4)
served = int(re.search(r"stopped after (\d+) frames", log).group(1))
assert side["frames"] == frames, "sidecar says %d frames, .amp holds %d" % (side["frames"], frames)
assert side["gaps"] == [], "recording has gaps: %r" % side["gaps"]
assert side["last_seq"] - side["first_seq"] + 1 == frames, "sequence numbers do not cover the recording"
assert frames >= served, "recording has %d frames, server processed %d" % (frames, served)
print("recording complete: %d frames" % frames)
PY
echo "ok"
