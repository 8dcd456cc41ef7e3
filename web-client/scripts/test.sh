#!/usr/bin/env bash
# Tests of the browser viewer: installs the pinned npm packages when node_modules is missing or
# older than package-lock.json, builds dist/, runs the decoder unit tests (node --test) and the
# end-to-end tests against `emalive serve` (they skip with a message until serve exists, or when
# chromium is missing; EMALIVE_E2E_STRICT=1 makes those skips failures).
# The decoder tests also read the C++ encoders' stream fixtures that ctest writes to
# <build>/tests/fixtures/stream (missing: skipped, or a failure with CI=true /
# EMALIVE_E2E_STRICT=1). The build is build/release unless EMALIVE_BUILD_DIR names another
# (it then also supplies the serve binary); EMALIVE_STREAM_FIXTURES and EMALIVE_BIN override each.
# Called by scripts/test.sh. Options: --no-e2e.
set -euo pipefail
cd "$(dirname "$0")/.."

e2e=1
for a in "$@"; do
  case "$a" in
    --no-e2e) e2e=0 ;;
    *) echo "usage: web-client/scripts/test.sh [--no-e2e]" >&2; exit 2 ;;
  esac
done

if [ -n "${EMALIVE_BUILD_DIR:-}" ]; then
  build_dir=$(cd .. && realpath -m "$EMALIVE_BUILD_DIR")
  export EMALIVE_STREAM_FIXTURES="${EMALIVE_STREAM_FIXTURES:-$build_dir/tests/fixtures/stream}"
  export EMALIVE_BIN="${EMALIVE_BIN:-$build_dir/server/cli/emalive}"
fi

bash scripts/build.sh
echo "web-client: unit tests" >&2
node --test test/*.test.js
if [ $e2e = 1 ]; then
  echo "web-client: end-to-end tests" >&2
  node ../tests/e2e/run.mjs
fi
