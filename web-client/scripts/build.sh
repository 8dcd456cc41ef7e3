#!/usr/bin/env bash
# Builds the browser viewer into web-client/dist/: installs the pinned npm packages when
# node_modules is missing or older than package-lock.json, then runs Vite.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "web-client: node and npm are needed (Node 18.19 or newer: Debian 12's nodejs and npm; scripts/setup.sh installs them)" >&2; exit 1
fi
# Vite 6 and playwright-core 1.61 (pinned in package-lock.json) support Node 18, Debian 12's own.
if ! node -e 'const [a,b]=process.versions.node.split(".").map(Number); process.exit(a>18||(a===18&&b>=19)?0:1)'; then
  echo "web-client: Node $(node --version) is too old, 18.19 or newer is needed" >&2; exit 1
fi
# npm ci when node_modules is absent or older than package-lock.json (npm records what it
# installed in node_modules/.package-lock.json)
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  echo "web-client: npm ci" >&2
  npm ci --no-audit --no-fund --loglevel=error
fi
npm run --silent build -- --logLevel warn
