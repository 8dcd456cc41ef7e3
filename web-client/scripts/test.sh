#!/usr/bin/env bash
# Tests of the browser viewer: installs the pinned npm packages when node_modules is missing or
# older than package-lock.json, builds dist/, runs the decoder unit tests (node --test) and the
# end-to-end tests against `emalive serve` (they skip with a message until serve exists, or when
# chromium is missing; EMALIVE_E2E_STRICT=1 makes those skips failures).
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

bash scripts/build.sh
echo "web-client: unit tests" >&2
node --test test/*.test.js
if [ $e2e = 1 ]; then
  echo "web-client: end-to-end tests" >&2
  node ../tests/e2e/run.mjs
fi
