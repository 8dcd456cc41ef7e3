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

if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "web-client: node and npm are needed (Debian: apt-get install nodejs npm)" >&2; exit 1
fi
# Vite 7 and playwright-core need Node >= 20.19 (Debian 12's own nodejs is 18: too old)
if ! node -e 'const [a,b]=process.versions.node.split(".").map(Number); process.exit(a>20||(a===20&&b>=19)?0:1)'; then
  echo "web-client: Node $(node --version) is too old, 20.19 or newer is needed (e.g. NodeSource's nodejs 20)" >&2; exit 1
fi
# npm ci when node_modules is absent or older than package-lock.json (npm records what it
# installed in node_modules/.package-lock.json)
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  echo "web-client: npm ci" >&2
  npm ci --no-audit --no-fund --loglevel=error
fi

npm run --silent build -- --logLevel warn
echo "web-client: unit tests" >&2
node --test test/*.test.js
if [ $e2e = 1 ]; then
  echo "web-client: end-to-end tests" >&2
  node ../tests/e2e/run.mjs
fi
