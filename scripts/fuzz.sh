#!/usr/bin/env bash
# Long fuzzing runs of the libFuzzer targets (tests/fuzz, clang ASan + UBSan build).
#   scripts/fuzz.sh [--seconds N] [--jobs J] [--build DIR] [--no-build] [TARGET...]
# Each target (default: all, `fuzz_*` in the build) runs N seconds (default 300) from its seed
# corpus (tests/fuzz/corpus/TARGET, read only) plus a growing work corpus
# (DIR/tests/fuzz/corpus-work/TARGET); J targets run at once (default 1; each uses one core).
# A crash, leak, sanitizer report or hang (> 10 s on one input) is written to
# DIR/fuzz-findings/TARGET/ (crash-*, leak-*, timeout-*, oom-*; slow-unit-* are kept, not counted): fix the cause, then copy the
# reproducer to tests/fuzz/corpus/TARGET/regression_<what> so every build replays it.
# Prints executions, coverage and findings per target; writes build/reliability/fuzz.tsv;
# exits 1 when anything was found.
# The build (DIR, default build/asan, the test command's clang ASan + UBSan + fuzzer build) is
# configured and its fuzzers built (brought up to date) here unless --no-build.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=300 jobs=1 build=build/asan targets=() rebuild=1
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --no-build) rebuild=0; shift ;;
    -h|--help) sed -n 2,14p "$0"; exit 0 ;;
    -*) echo "usage: scripts/fuzz.sh [--seconds N] [--jobs J] [--build DIR] [--no-build] [TARGET...]" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done

if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG" \
    -DEMALIVE_SANITIZE=ON -DEMALIVE_FUZZ=ON -DEMALIVE_BENCH=OFF >/dev/null
fi
grep -q '^EMALIVE_FUZZ:BOOL=ON' "$build/CMakeCache.txt" ||
  { echo "fuzz: $build is not a fuzzing build (EMALIVE_FUZZ=ON)" >&2; exit 1; }
[ $rebuild = 0 ] || cmake --build "$build" --target fuzzers
if [ ${#targets[@]} = 0 ]; then
  for f in tests/fuzz/fuzz_*.cpp; do
    t=$(basename "$f" .cpp)
    [ -x "$build/tests/fuzz/$t" ] && targets+=("$t")
  done
fi

logs="$build/fuzz-logs" findings="$build/fuzz-findings"
mkdir -p "$logs" "$findings" build/reliability
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# Extra seeds from the real recordings beside the project (not in the repository: their licences
# are not ours), cut to their first KB so libFuzzer's input size limit stays small.
shared="${EMALIVE_SHARED_DATA_DIR:-../shared/data}" real="$build/fuzz-real-seeds"
rm -rf "$real"
realSeed() {  # TARGET FILE BYTES
  [ -f "$shared/$2" ] || return 0
  mkdir -p "$real/$1"
  head -c "$3" "$shared/$2" >"$real/$1/$(echo "$2" | tr / _)"
}
realSeed fuzz_ag500_amp ag500-tapadm-demo/0001.amp 8640
realSeed fuzz_ag500_pos ag500-tapadm-demo/0001.pos 8400
realSeed fuzz_ag50x_pos ag501-greek/0021.pos 12288
realSeed fuzz_carstens_txt ag501-greek/0021.txt 8192
for f in ag500-tapadm-demo/0001.amp ag500-tapadm-demo/0001.pos ag501-greek/0021.pos ag501-greek/0021.txt; do
  realSeed fuzz_auto_detect "$f" 8192
done

# One target: runs libFuzzer, keeps its log; never fails itself (the summary below judges).
runOne() {
  local t=$1 bin="$build/tests/fuzz/$1" work="$build/tests/fuzz/corpus-work/$1" extra=()
  rm -rf "$findings/$t"  # this run's findings only
  mkdir -p "$work" "$findings/$t"
  [ -d "$real/$t" ] && extra=("$real/$t")
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/$t/" "$work" "tests/fuzz/corpus/$t" "${extra[@]}" >"$logs/$t.log" 2>&1 || true
}
export -f runOne
export build seconds logs findings real
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'runOne {}'

found=0
: >build/reliability/fuzz.tsv
printf '%-24s %12s %8s %8s %8s  %s\n' target executions exec/s cov corpus findings
for t in "${targets[@]}"; do
  log="$logs/$t.log"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  corp=$(grep -o 'corp: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  artifacts=$(find "$findings/$t" -type f ! -name 'slow-unit-*' | wc -l)
  # A run that died before its final stats (crash, sanitizer report) counts as a finding too.
  if [ -z "$execs" ] || [ "$artifacts" != 0 ]; then
    found=1; held=no
    what=$(find "$findings/$t" -type f ! -name 'slow-unit-*' -printf '%f ' | head -c 300)
    note="${what:-died without final stats, see $log}"
  else
    held=yes note="none"
  fi
  printf '%-24s %12s %8s %8s %8s  %s\n' "$t" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${corp:-?}" "$note"
  seeds="$(find "tests/fuzz/corpus/$t" -type f 2>/dev/null | wc -l)"
  [ -d "$real/$t" ] && seeds="$seeds + $(find "$real/$t" -type f | wc -l) real-file"
  printf 'fuzz: %s\tlibFuzzer %s s, clang ASan + UBSan, %s seed inputs\t%s\t%s executions (%s/s), coverage %s, corpus %s, findings: %s\n' \
    "$t" "$seconds" "$seeds" "$held" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${corp:-?}" "$note" >>build/reliability/fuzz.tsv
done
if [ $found = 1 ]; then
  echo "fuzz: findings in $findings (logs in $logs)"
  exit 1
fi
echo "fuzz: no crash, leak, sanitizer report or hang in ${#targets[@]} targets"
