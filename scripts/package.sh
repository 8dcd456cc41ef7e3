#!/usr/bin/env bash
# Builds the Debian package build/package/emalive_VERSION_amd64.deb from the release build and the
# built viewer (scripts/test.sh builds both first; without them this script builds them):
#   /usr/bin/emalive                          the program (stripped)
#   /usr/share/emalive/web/                   the viewer (web-client/dist)
#   /usr/share/emalive/config/                default.json, layouts/, rigs/, assets/ (the demo rig's
#                                             meshes): `serve` finds both from /usr/bin/emalive
#                                             (server/daemon/data_folders.hpp)
#   /etc/emalive/emalive.json                 the service's configuration (a conffile)
#   /lib/systemd/system/emalive.service       the unit: system user emalive, ProtectSystem=strict,
#                                             recordings under /var/lib/emalive (not started on
#                                             install: name the device first)
#   /usr/share/doc/emalive/                   README, docs, copyright
# Depends: from the shared libraries the program links (dpkg-shlibdeps).
# Usage: scripts/package.sh [BUILD_DIR]   (default build/release)
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=${1:-build/release}
exe="$build_dir/server/cli/emalive"
if [ ! -x "$exe" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build_dir" -j "$(nproc)" --target emalive
fi
[ -f web-client/dist/index.html ] || bash web-client/scripts/build.sh
for tool in dpkg-deb dpkg-shlibdeps; do
  command -v "$tool" >/dev/null || { echo "package: $tool is missing (Debian's dpkg-dev)" >&2; exit 1; }
done

version=$("$exe" --version)
arch=$(dpkg --print-architecture)
out=build/package
root="$out/root"
rm -rf "$root" "$out/shlibs"
mkdir -p "$root/DEBIAN" "$root/usr/bin" "$root/usr/share/emalive" "$root/etc/emalive" \
  "$root/lib/systemd/system" "$root/usr/share/doc/emalive"

install -m 0755 "$exe" "$root/usr/bin/emalive"
strip --strip-unneeded "$root/usr/bin/emalive"
cp -r web-client/dist "$root/usr/share/emalive/web"
mkdir -p "$root/usr/share/emalive/config"
cp config/default.json "$root/usr/share/emalive/config/"
cp -r config/layouts config/rigs config/assets "$root/usr/share/emalive/config/"
# The service's configuration: the defaults, recordings in the state folder.
python3 - config/default.json "$root/etc/emalive/emalive.json" <<'EOF'
import json, sys
c = json.load(open(sys.argv[1]))
c["recording"]["dir"] = "/var/lib/emalive/recordings"
json.dump(c, open(sys.argv[2], "w"), indent=2)
open(sys.argv[2], "a").write("\n")
EOF
chmod 0644 "$root/etc/emalive/emalive.json"
install -m 0644 config/emalive.service "$root/lib/systemd/system/emalive.service"
cp README.md "$root/usr/share/doc/emalive/"
cp -r docs "$root/usr/share/doc/emalive/docs"
cat > "$root/usr/share/doc/emalive/copyright" <<'EOF'
Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/
Upstream-Name: emalive
Comment: the demo rig's meshes: see /usr/share/emalive/config/assets/LICENSE
EOF
find "$root" -type d -exec chmod 0755 {} +

# Depends from the linked shared libraries.
mkdir -p "$out/shlibs/debian"
printf 'Source: emalive\n\nPackage: emalive\nArchitecture: any\n' >"$out/shlibs/debian/control"
depends=$(cd "$out/shlibs" && dpkg-shlibdeps -O "$PWD/../root/usr/bin/emalive" 2>/dev/null | sed -n 's/^shlibs:Depends=//p')
[ -n "$depends" ] || { echo "package: dpkg-shlibdeps found no dependencies" >&2; exit 1; }

installed_kb=$(du -sk --exclude=DEBIAN "$root" | cut -f1)
cat >"$root/DEBIAN/control" <<EOF
Package: emalive
Version: $version
Architecture: $arch
Maintainer: emalive developers <emalive@localhost>
Installed-Size: $installed_kb
Depends: $depends, passwd
Section: science
Priority: optional
Description: live electromagnetic articulography (EMA) streaming
 emalive turns the articulographs of speech labs (Carstens AG500/AG501 through
 cs5recorder, NDI Wave through RTC3D, serial and USB devices, recorded sweeps)
 into a live motion-capture source: it solves AG500 sensor poses, corrects for
 head movement, drives a tongue and jaw rig and streams coils, BVH and the
 deformed tongue over WebSockets to the browser viewer it serves itself, while
 recording every frame.
EOF
echo /etc/emalive/emalive.json >"$root/DEBIAN/conffiles"

cat >"$root/DEBIAN/postinst" <<'EOF'
#!/bin/sh
# The system user the service runs as, and its state folder (the recordings).
set -e
if [ "$1" = configure ]; then
  if ! getent passwd emalive >/dev/null; then
    useradd --system --user-group --home-dir /var/lib/emalive --no-create-home \
      --shell /usr/sbin/nologin --comment "emalive daemon" emalive
  fi
  for g in dialout plugdev; do
    if getent group "$g" >/dev/null; then usermod -a -G "$g" emalive; fi
  done
  install -d -o emalive -g emalive -m 0750 /var/lib/emalive
  if [ -d /run/systemd/system ]; then systemctl daemon-reload >/dev/null || true; fi
fi
exit 0
EOF
cat >"$root/DEBIAN/prerm" <<'EOF'
#!/bin/sh
set -e
if [ -d /run/systemd/system ] && [ "$1" = remove ]; then
  systemctl stop emalive.service >/dev/null 2>&1 || true
  systemctl disable emalive.service >/dev/null 2>&1 || true
fi
exit 0
EOF
cat >"$root/DEBIAN/postrm" <<'EOF'
#!/bin/sh
# The recordings in /var/lib/emalive and the system user are kept, even on purge: recordings are
# data, not configuration.
set -e
if [ -d /run/systemd/system ]; then systemctl daemon-reload >/dev/null 2>&1 || true; fi
exit 0
EOF
chmod 0755 "$root/DEBIAN/postinst" "$root/DEBIAN/prerm" "$root/DEBIAN/postrm"

deb="$out/emalive_${version}_${arch}.deb"
rm -f "$deb"
dpkg-deb --root-owner-group -Zxz --build "$root" "$deb" >/dev/null
echo "package: $deb ($(du -h "$deb" | cut -f1); Depends: $depends)" >&2
