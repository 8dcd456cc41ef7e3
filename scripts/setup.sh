#!/usr/bin/env bash
# Installs the Debian packages emalive needs, only those missing. Idempotent and quiet when
# everything is present. Runs as root, or through sudo.
#   scripts/setup.sh          what building and running `emalive serve` needs (scripts/run.sh)
#   scripts/setup.sh --test   that and what the tests need (scripts/test.sh): clang and its
#                             sanitizer runtimes and symbolizer (llvm), GoogleTest, Google
#                             Benchmark, socat, umockdev, Chromium, Blender and the Python
#                             clients' packages
# Node and npm (the viewer's build) come from Debian 12 (Node 18) unless a `node` and `npm` are
# already on PATH: web-client/scripts/build.sh accepts Node 18.19 or newer.
set -euo pipefail

want_test=0
for a in "$@"; do
  case "$a" in
    --test) want_test=1 ;;
    *) echo "usage: scripts/setup.sh [--test]" >&2; exit 2 ;;
  esac
done

# Building and running: the compiler, CMake, and the libraries the daemon links.
run_packages=(
  build-essential cmake ninja-build pkg-config ca-certificates
  libeigen3-dev nlohmann-json3-dev libcli11-dev zlib1g-dev
  libasio-dev libwebsocketpp-dev libusb-1.0-0-dev libspdlog-dev
  libmeshoptimizer-dev libnanoflann-dev
)
# The tests: sanitizers and fuzzers (clang), the test frameworks, the real parts the tests drive
# (pseudo-terminals through socat, USB under umockdev, headless Chromium, Blender's importers,
# the Python WebSocket clients). The .deb's tools (dpkg-deb, dpkg-shlibdeps) come with
# build-essential.
test_packages=(
  git clang libclang-rt-14-dev llvm
  libgtest-dev libgmock-dev libbenchmark-dev
  socat umockdev libumockdev-dev
  python3-websockets python3-numpy
  blender chromium
)

packages=("${run_packages[@]}")
[ $want_test = 1 ] && packages+=("${test_packages[@]}")

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
# By command, not by package: a NodeSource or nvm Node (which bundles npm) is as good.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  missing+=(nodejs npm)
fi

if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  # A fresh machine has empty package lists: update once before the first install.
  "${sudo_cmd[@]}" apt-get update -qq >/dev/null
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
