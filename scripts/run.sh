#!/usr/bin/env bash
# Sets up the machine, builds emalive (release) and runs the main job on the embedded default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/release -j "$(nproc)"
exec bash scripts/main_job.sh build/release/server/cli/emalive "$@"
