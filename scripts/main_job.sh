#!/usr/bin/env bash
# The main job on the embedded default. Until the daemon lands: simulate a session and describe it.
set -euo pipefail
emalive=$1; shift
out=$(mktemp -d)
"$emalive" simulate "$out" --seconds 10 --seed 1
"$emalive" info "$out/0001.amp"
