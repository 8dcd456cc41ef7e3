#!/usr/bin/env bash
# Installs every Debian package emalive needs to build and test, only when missing.
# Idempotent and quiet when everything is present. Runs as root, or through sudo.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  clang libclang-rt-14-dev
  libeigen3-dev nlohmann-json3-dev libcli11-dev zlib1g-dev
  libasio-dev libwebsocketpp-dev libusb-1.0-0-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  socat umockdev libumockdev-dev
  python3-websockets
  libmeshoptimizer-dev libnanoflann-dev
  blender python3-numpy
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  # A fresh machine has empty package lists: update once before the first install.
  "${sudo_cmd[@]}" apt-get update -qq >/dev/null
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
