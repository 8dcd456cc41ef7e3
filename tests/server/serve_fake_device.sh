#!/bin/bash
# Integration: `emalive fake-device --pty` (the device link over a pseudo-terminal, with stalls)
# -> `emalive serve --source serial:PTY --record DIR` -> the Python example client. Checks that
# the client receives every sequence number in order at 200 Hz across the device stalls, and
# that the recording is complete (no gaps, sidecar complete) after SIGTERM.
# Usage: serve_fake_device.sh EMALIVE CLIENT.py SOURCE_URI
set -u
source "$(dirname "$0")/serve_port.sh"
emalive=$1; client=$2; source=$3
if ! /usr/bin/python3 -c 'import websockets' 2>/dev/null; then
  echo "python3-websockets is not installed (scripts/setup.sh installs it); skipping"; exit 77
fi
work=$(mktemp -d); dev=""; srv=""
trap '[ -n "$srv" ] && kill "$srv" 2>/dev/null; [ -n "$dev" ] && kill "$dev" 2>/dev/null; rm -rf "$work"' EXIT
"$emalive" fake-device --pty --source "$source" --stall-ms 300 --stall-every 1 >"$work/dev" 2>"$work/dev.err" &
dev=$!
pty=""
for _ in $(seq 100); do
  pty=$(grep -o '/dev/pts/[0-9]*' "$work/dev" | head -1)
  [ -n "$pty" ] && break
  sleep 0.1
done
[ -n "$pty" ] || { echo "fake-device gave no PTY:"; cat "$work/dev" "$work/dev.err"; exit 1; }
"$emalive" serve --source "serial:$pty" --port 0 --record "$work/rec" >"$work/log" 2>&1 &
srv=$!
waitForServePort "$work/log"
# 600 frames = 3 s of device time: at least two stalls of 300 ms on the way.
/usr/bin/python3 "$client" --url "ws://127.0.0.1:$port/" --frames 600 --quiet --check-order --timeout 20 || { cat "$work/log"; exit 1; }
kill -TERM "$srv"; wait "$srv"; rc=$?; srv=""
cat "$work/log"
[ "$rc" -eq 0 ] || { echo "serve exited with $rc after SIGTERM"; exit 1; }
side=$(ls "$work"/rec/*.json | head -1)
/usr/bin/python3 - "$side" <<'PY' || exit 1
import json, os, sys
side = json.load(open(sys.argv[1]))
amp = sys.argv[1][:-5] + ".amp"
frames = os.path.getsize(amp) // (12 * 6 * 4)
assert side.get("complete") is True, "sidecar not complete"
assert side["frames"] == frames, "sidecar %d frames, .amp %d" % (side["frames"], frames)
assert side["gaps"] == [], "recording has gaps: %r" % side["gaps"][:5]
assert frames >= 600, "only %d frames recorded" % frames
states = [e["state"] for e in side["status_events"]]
print("recording complete: %d frames, source states %s" % (frames, states))
PY
echo ok
