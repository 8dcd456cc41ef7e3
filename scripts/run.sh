#!/usr/bin/env bash
# Sets up the machine, builds emalive (release) and the browser viewer, and runs the main job on
# the embedded default: `emalive serve` streaming a simulated session, viewer on
# http://127.0.0.1:8080 (Ctrl-C stops it). Extra arguments go to `emalive serve`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Only the `emalive` program: the tests and benchmarks (and the packages they need) are
# scripts/test.sh's.
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DEMALIVE_TESTS=OFF -DEMALIVE_BENCH=OFF >/dev/null
cmake --build build/release -j "$(nproc)" --target emalive
bash web-client/scripts/build.sh
echo "emalive: viewer on http://127.0.0.1:8080 (Ctrl-C to stop)" >&2
exec build/release/server/cli/emalive serve "$@"
