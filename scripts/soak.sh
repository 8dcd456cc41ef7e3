#!/usr/bin/env bash
# Soak test: `emalive serve` on the fake device (socat PTY pair, recorder on) for --seconds N
# under a swarm of clients that connect, subscribe, stall and leave at random; then checks that
# the recording lost no frame, RSS grew < 5 % after warm-up, no fd leaked and the latency p99
# did not grow (tests/soak/soak.py explains each check and its tolerance). Prints the figures,
# writes build/reliability/soak.tsv, exits 1 on a failed check.
#   scripts/soak.sh [--seconds N] [--swarm CLIENTS] [--build DIR] [--keep]
# Defaults: 120 s (the CI run), 12 swarm clients, the release build (build/release, built here if
# missing). The documented long run is --seconds 3600.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=120 swarm=12 build=build/release keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --swarm) swarm=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "usage: scripts/soak.sh [--seconds N] [--swarm CLIENTS] [--build DIR] [--keep]" >&2; exit 2 ;;
  esac
done
for tool in socat /usr/bin/python3; do
  command -v "$tool" >/dev/null || { echo "soak: $tool is missing (scripts/setup.sh installs it)" >&2; exit 1; }
done
/usr/bin/python3 -c 'import websockets' 2>/dev/null ||
  { echo "soak: python3-websockets is missing (scripts/setup.sh installs it)" >&2; exit 1; }
if [ ! -x "$build/server/cli/emalive" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" --target emalive
fi
work=()
if [ $keep = 1 ]; then work=(--work "$(mktemp -d /tmp/emalive-soak-XXXXXX)"); fi
mkdir -p build/reliability
exec /usr/bin/python3 tests/soak/soak.py "$build/server/cli/emalive" --seconds "$seconds" --swarm "$swarm" \
  --tsv build/reliability/soak.tsv "${work[@]}"
