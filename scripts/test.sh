#!/usr/bin/env bash
# Sets up the machine, builds and runs every test of emalive:
#   1. the release build (gcc, build/release): unit, integration and real-file tests, every fuzz
#      corpus replayed as a regression test, then the browser viewer's unit tests and its
#      end-to-end tests in headless Chromium against `emalive serve`;
#   2. the fuzzing build (clang, ASan + UBSan + libFuzzer, build/fuzz): each fuzz target runs for
#      EMALIVE_FUZZ_SECONDS (default 10 s).
# Options:
#   --sanitize   also build everything with clang ASan + UBSan (build/sanitize) and run the
#                whole test suite there (slower; about twice the release build's time)
#   --release-only / --fuzz-only   run one part.
set -euo pipefail
cd "$(dirname "$0")/.."

release=1 fuzz=1 sanitize=0
for a in "$@"; do
  case "$a" in
    --sanitize) sanitize=1 ;;
    --release-only) fuzz=0 ;;
    --fuzz-only) release=0 ;;
    *) echo "usage: scripts/test.sh [--sanitize] [--release-only|--fuzz-only]" >&2; exit 2 ;;
  esac
done

bash scripts/setup.sh
jobs=$(nproc)

if [ $release = 1 ]; then
  cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build/release -j "$jobs"
  # The viewer first: its pinned three.js also serves the BVH cross-check in ctest.
  bash web-client/scripts/build.sh
  ctest --test-dir build/release --output-on-failure -j "$jobs"
  # In CI a missing precondition of the browser tests (chromium, the serve binary) is a failure.
  if [ "${CI:-}" = true ]; then export EMALIVE_E2E_STRICT=1; fi
  bash web-client/scripts/test.sh
fi

sanitizer_env=(ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1)
fuzz_seconds="${EMALIVE_FUZZ_SECONDS:-10}"

if [ $fuzz = 1 ]; then
  CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DEMALIVE_SANITIZE=ON -DEMALIVE_FUZZ=ON -DEMALIVE_BENCH=OFF -DEMALIVE_FUZZ_SECONDS="$fuzz_seconds" >/dev/null
  cmake --build build/fuzz -j "$jobs" --target fuzzers
  env "${sanitizer_env[@]}" ctest --test-dir build/fuzz --output-on-failure -j "$jobs" -L fuzz
fi

if [ $sanitize = 1 ]; then
  CC=clang CXX=clang++ cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DEMALIVE_SANITIZE=ON -DEMALIVE_BENCH=OFF >/dev/null
  cmake --build build/sanitize -j "$jobs"
  env "${sanitizer_env[@]}" ctest --test-dir build/sanitize --output-on-failure -j "$jobs"
fi
