#!/usr/bin/env bash
# Sets up the machine, builds and runs every test of emalive:
#   1. release (gcc, build/release): unit, integration and real-file tests, every fuzz corpus
#      replayed as a regression test, the browser viewer's unit and end-to-end tests (headless
#      Chromium against `emalive serve`), the Debian package (scripts/package.sh, checked and
#      installed by tests/package/package_test.sh), then the soak (scripts/soak.sh: 120 s when CI=true or
#      with --soak, else a 20 s smoke run);
#   2. ASan + UBSan (clang, build/asan, with libFuzzer coverage): the ctest suite but the long
#      numerical evaluations (label numeric, run in part 1), in which each fuzz target runs for
#      EMALIVE_FUZZ_SECONDS (default 6 s) from its seed corpus;
#   3. TSan (clang, build/tsan): the threaded tests (ctest -L threaded: frame queue, recorder,
#      the drivers, the hub, the rig stage, record/fake-device) and the `serve` scripts.
# Every sanitizer report fails its test (halt_on_error/abort_on_error) and is also written to
#   build/<asan|tsan>/sanitizer-reports/, which must stay empty: a report from a child process
#   whose exit status a test ignores still counts. Suppressions (third-party code only, each with
#   its reason) are in tests/sanitizers/.
# Each part writes its rows to build/reliability/*.tsv; docs/reliability.md is regenerated from
# them at the end (scripts/reliability_table.sh). Part times are printed at the end.
# Options:
#   --release-only | --asan-only (alias --fuzz-only) | --tsan-only   run one part
#   --soak      the 120 s soak even outside CI;   --no-soak   skip the soak
set -euo pipefail
cd "$(dirname "$0")/.."

release=1 asan=1 tsan=1 soak_s=20
[ "${CI:-}" = true ] && soak_s=120
for a in "$@"; do
  case "$a" in
    --release-only) asan=0 tsan=0 ;;
    --asan-only|--fuzz-only) release=0 tsan=0 ;;
    --tsan-only) release=0 asan=0 ;;
    --soak) soak_s=120 ;;
    --no-soak) soak_s=0 ;;
    --sanitize) ;;  # the sanitizer parts now always run
    *) echo "usage: scripts/test.sh [--release-only|--asan-only|--tsan-only] [--soak|--no-soak]" >&2; exit 2 ;;
  esac
done

failed=()
times=()
t0=$SECONDS
minutes() { awk -v s="$1" 'BEGIN { printf "%.1f", s / 60 }'; }
lap() { times+=("$(printf '%-28s %5s min' "$1" "$(minutes $((SECONDS - t0)))")"); t0=$SECONDS; }
bash scripts/setup.sh --test
lap "setup (packages)"
jobs=$(nproc)
mkdir -p build/reliability

# ctestSummary LOG: the "N% tests passed, F tests failed out of T" line of a ctest log.
ctestSummary() {
  local line
  line=$(grep -E '[0-9]+% tests passed' "$1" | tail -1)
  echo "${line:-no ctest summary}"
}

# sanitizerPart NAME DIR "WHAT" MINUTES_BUILD CTEST_ARGS...: runs ctest with the sanitizer env,
# counts the reports, writes build/reliability/NAME.tsv. Leaves the result in $part_ok.
sanitizerPart() {
  local name=$1 dir=$2 what=$3 build_min=$4; shift 4
  local reports="$PWD/$dir/sanitizer-reports" log="$dir/ctest.log" rc=0 t=$SECONDS
  rm -rf "$reports"; mkdir -p "$reports"
  env "${sanitizer_env[@]}" ctest --test-dir "$dir" --output-on-failure -j "$jobs" "$@" 2>&1 | tee "$log" || rc=1
  local n_reports
  # Every report ends with "SUMMARY: <Sanitizer>: ..."; files without one hold only notes
  # (e.g. "Symbolizer buffer too small" while matching suppressions) and do not count.
  n_reports=$( (grep -l '^SUMMARY: ' -r "$reports" || true) | wc -l)
  if [ "$n_reports" != 0 ]; then
    echo "== $n_reports sanitizer report(s) in $reports:"
    grep -l '^SUMMARY: ' -r "$reports" | xargs -I{} sh -c 'echo "--- $1"; head -60 "$1"' _ {}
    rc=1
  fi
  part_ok=yes; [ $rc = 0 ] || part_ok=no
  printf 'sanitizers: %s\t%s\t%s\t%s; %d sanitizer reports; build %s min, tests %s min (%d cores)\n' \
    "$name" "$what" "$part_ok" "$(ctestSummary "$log")" "$n_reports" "$build_min" \
    "$(minutes $((SECONDS - t)))" "$jobs" >"build/reliability/$name.tsv"
  [ $part_ok = yes ] || failed+=("$name")
}

if [ $release = 1 ]; then
  cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DEMALIVE_TESTS=ON -DEMALIVE_BENCH=ON >/dev/null
  cmake --build build/release -j "$jobs"
  lap "release build"
  # The viewer first: its pinned three.js also serves the BVH cross-check in ctest.
  bash web-client/scripts/build.sh
  # The fault-injection and security tests append their rows to $EMALIVE_RELIABILITY_DIR/*.tsv:
  # start from empty files (the rows of the other scripts are kept).
  for f in build/reliability/*.tsv; do
    case "$(basename "$f")" in asan.tsv|asan-serve.tsv|tsan.tsv|tsan-serve.tsv|soak.tsv|fuzz.tsv) ;; *) rm -f "$f" ;; esac
  done
  EMALIVE_RELIABILITY_DIR="$PWD/build/reliability" \
    ctest --test-dir build/release --output-on-failure -j "$jobs" || failed+=(release-ctest)
  # In CI a missing precondition of the browser tests (chromium, the serve binary) is a failure.
  if [ "${CI:-}" = true ]; then export EMALIVE_E2E_STRICT=1; fi
  bash web-client/scripts/test.sh || failed+=(web-client)
  lap "release tests + viewer"
  # The .deb from this build: its contents, then installed, served from and purged (as root;
  # in CI a skip of that part is a failure).
  if bash scripts/package.sh; then
    pkg_rc=0
    EMALIVE_PACKAGE_STRICT=$([ "${CI:-}" = true ] && echo 1 || echo 0) \
      bash tests/package/package_test.sh build/package/emalive_*_"$(dpkg --print-architecture)".deb || pkg_rc=$?
    [ $pkg_rc = 0 ] || [ $pkg_rc = 77 ] || failed+=(package)
  else
    failed+=(package)
  fi
  lap "package"
  if [ "$soak_s" != 0 ]; then
    bash scripts/soak.sh --seconds "$soak_s" || failed+=(soak)
    lap "soak ($soak_s s)"
  fi
fi

# The sanitizer builds keep -O2 for the libraries (at -O1 an ASan `serve` falls behind a 200 Hz
# device on 2 cores and the fault scripts lose frames; the test code itself is -O1 in every
# build, tests/CMakeLists.txt) but only line tables for debug info (-gline-tables-only:
# file:line in every report, a good part of the compile time saved against full -g, as OSS-Fuzz
# builds do).
san_flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DEMALIVE_BENCH=OFF
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG"
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG")

if [ $asan = 1 ]; then
  sanitizer_env=(
    "EMALIVE_UNDER_SANITIZER=address"
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:log_path=$PWD/build/asan/sanitizer-reports/asan"
    "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$PWD/build/asan/sanitizer-reports/ubsan"
    "LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp")
  CC=clang CXX=clang++ cmake -S . -B build/asan -G Ninja "${san_flags[@]}" \
    -DEMALIVE_SANITIZE=ON -DEMALIVE_FUZZ=ON -DEMALIVE_FUZZ_SECONDS="${EMALIVE_FUZZ_SECONDS:-6}" >/dev/null
  t=$SECONDS
  # Everything but the tests labelled numeric (tests/CMakeLists.txt says why), the fuzzers and
  # the binaries the scripts run.
  cmake --build build/asan -j "$jobs" --target sanitized_tests
  build_min=$(minutes $((SECONDS - t)))
  lap "asan build"
  # In two more runs, with the reasons:
  #  - the serve scripts (server.*, faults.*, security.*) run next, one at a time: each starts
  #    `emalive serve` (and often fake-device and Python clients) against real-time checks, and
  #    two of them side by side under ASan starve each other on 2 cores. EMALIVE_UNDER_SANITIZER
  #    tells them to skip only checks of arrival timing (docs/reliability.md).
  #  - the umockdev tests run last without log_path: opening the report file at sanitizer start
  #    goes through umockdev's preloaded open() before it is ready and crashes. Their reports go
  #    to stderr and abort the test (abort_on_error / halt_on_error), so they still fail on one.
  serve_scripts='^(server|faults|security)\.'
  sanitizerPart asan build/asan \
    "clang ASan + UBSan: the ctest suite but the numeric evaluations, fuzz targets ${EMALIVE_FUZZ_SECONDS:-6} s each" "$build_min" \
    -LE numeric -E "$serve_scripts|^(UsbSourceTest|UsbReplug)\\.|_NOT_BUILT\$"
  jobs=1 sanitizerPart asan-serve build/asan "clang ASan + UBSan: the serve scripts, one at a time" "$build_min" \
    -R "$serve_scripts"
  if ! env ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp" \
      ctest --test-dir build/asan --output-on-failure -R '^(UsbSourceTest|UsbReplug)\.'; then
    failed+=("asan (umockdev tests)")
  fi
  lap "asan tests"
fi

if [ $tsan = 1 ]; then
  serve_scripts='^(server|faults|security)\.'
  sanitizer_env=(
    "EMALIVE_UNDER_SANITIZER=thread"
    "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:log_path=$PWD/build/tsan/sanitizer-reports/tsan:suppressions=$PWD/tests/sanitizers/tsan.supp")
  CC=clang CXX=clang++ cmake -S . -B build/tsan -G Ninja "${san_flags[@]}" -DEMALIVE_SANITIZE=thread >/dev/null
  t=$SECONDS
  cmake --build build/tsan -j "$jobs" --target threaded_tests
  build_min=$(minutes $((SECONDS - t)))
  lap "tsan build"
  # As under ASan: the threaded tests in parallel, then the serve scripts one at a time (with
  # EMALIVE_UNDER_SANITIZER: under TSan's 5-15x slowdown the server may fall behind the 200 Hz
  # device and drop frames by policy; the scripts then check that every missed frame is a
  # counted drop, and that the recording still holds every frame), then the umockdev tests
  # without log_path (see the ASan part above).
  sanitizerPart tsan build/tsan "clang TSan: the threaded tests (ctest -L threaded)" \
    "$build_min" -L threaded -E "$serve_scripts|^(UsbSourceTest|UsbReplug)\\."
  jobs=1 sanitizerPart tsan-serve build/tsan "clang TSan: the serve scripts, one at a time" "$build_min" \
    -R "$serve_scripts"
  if ! env "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/sanitizers/tsan.supp" \
      ctest --test-dir build/tsan --output-on-failure -R '^(UsbSourceTest|UsbReplug)\.'; then
    failed+=("tsan (umockdev tests)")
  fi
  lap "tsan tests"
fi

bash scripts/reliability_table.sh
echo "== times"
printf '%s\n' "${times[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  # The failed checks' figures last, where a truncated CI log still shows them.
  echo "== failed checks (build/reliability/*.tsv)"
  cat build/reliability/*.tsv 2>/dev/null | awk -F'\t' '$3 == "no" { print $1 ": " $4 }' | cut -c1-600 || true
  echo "FAILED: ${failed[*]}"
  exit 1
fi
echo "all tests passed"
