#!/usr/bin/env bash
# Sets up the machine, builds and runs every test of emalive:
#   1. the release build (gcc): unit, integration and fuzz-corpus regression tests, then the
#      browser viewer's unit tests and its end-to-end tests in headless Chromium against serve;
#   2. the sanitizer build (clang, ASan + UBSan): the same tests again, plus each libFuzzer
#      target for a short run (EMALIVE_FUZZ_SECONDS, default 10 s each).
# Options: --release-only, --sanitize-only. Build trees: build/release, build/sanitize.
set -euo pipefail
cd "$(dirname "$0")/.."

release=1 sanitize=1
for a in "$@"; do
  case "$a" in
    --release-only) sanitize=0 ;;
    --sanitize-only) release=0 ;;
    *) echo "usage: scripts/test.sh [--release-only|--sanitize-only]" >&2; exit 2 ;;
  esac
done

bash scripts/setup.sh
jobs=$(nproc)

if [ $release = 1 ]; then
  cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build/release -j "$jobs"
  ctest --test-dir build/release --output-on-failure -j "$jobs"
  # In CI a missing precondition of the browser tests (chromium, the serve binary) is a failure.
  if [ "${CI:-}" = true ]; then export EMALIVE_E2E_STRICT=1; fi
  bash web-client/scripts/test.sh
fi

if [ $sanitize = 1 ]; then
  CC=clang CXX=clang++ cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DEMALIVE_SANITIZE=ON -DEMALIVE_FUZZ=ON -DEMALIVE_BENCH=OFF \
    -DEMALIVE_FUZZ_SECONDS="${EMALIVE_FUZZ_SECONDS:-10}" >/dev/null
  cmake --build build/sanitize -j "$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/sanitize --output-on-failure -j "$jobs"
fi
