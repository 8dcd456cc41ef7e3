#!/usr/bin/env bash
# The Debian package (scripts/package.sh): its contents and control fields, then - as root, when
# no emalive package is installed already - a real install with dpkg -i, `emalive serve` run from
# the installed files only (working directory /, a port of its own, as the package's user),
# and dpkg --purge. Usage: tests/package/package_test.sh DEB
# Exit 0 passed, 1 failed, 77 skipped the install part with a message (contents were checked);
# EMALIVE_PACKAGE_STRICT=1 (CI) makes that skip a failure.
set -uo pipefail
deb=${1:?usage: package_test.sh DEB}
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }
pass() { echo "ok - $*"; }

# ---- contents ----
listing=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/emalive ./usr/share/emalive/web/index.html ./usr/share/emalive/config/default.json \
    ./usr/share/emalive/config/layouts/ag501-12.json ./usr/share/emalive/config/layouts/wave-16.json \
    ./usr/share/emalive/config/rigs/mngu0.json ./usr/share/emalive/config/assets/tongue.ply \
    ./etc/emalive/emalive.json ./lib/systemd/system/emalive.service ./usr/share/doc/emalive/copyright; do
  grep -qxF "$f" <<<"$listing" || fail "$deb lacks $f"
done
grep -q '^\./usr/share/emalive/web/assets/.*\.js$' <<<"$listing" || fail "$deb lacks the viewer's scripts"
[ $fails = 0 ] && pass "contents: program, viewer, config, layouts, rigs, assets, unit, conffile"
depends=$(dpkg-deb -f "$deb" Depends)
for lib in libc6 libstdc++6 libusb-1.0-0 libspdlog; do
  grep -q "$lib" <<<"$depends" || fail "Depends lacks $lib: $depends"
done
pass "Depends: $depends"
[ "$(dpkg-deb -f "$deb" Package)" = emalive ] || fail "Package is not emalive"
dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles | grep -qx /etc/emalive/emalive.json ||
  fail "conffiles does not list /etc/emalive/emalive.json"
unit=$(dpkg-deb --fsys-tarfile "$deb" | tar -xO ./lib/systemd/system/emalive.service)
for line in "User=emalive" "ProtectSystem=strict" "StateDirectory=emalive" \
    "ExecStart=/usr/bin/emalive serve --config /etc/emalive/emalive.json"; do
  grep -qxF "$line" <<<"$unit" || fail "emalive.service lacks $line"
done
if command -v systemd-analyze >/dev/null; then
  tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
  printf '%s\n' "$unit" >"$tmp/emalive.service"
  # Only the unit's own syntax: the program is not installed here.
  out=$(systemd-analyze verify "$tmp/emalive.service" 2>&1 | grep -v 'is not executable' || true)
  [ -z "$out" ] || fail "systemd-analyze verify: $out"
fi
pass "control fields, conffile and unit"

# ---- install, serve, purge ----
skip() {
  echo "SKIP install: $*" >&2
  if [ "${EMALIVE_PACKAGE_STRICT:-}" = 1 ]; then fails=$((fails + 1)); fi
  [ $fails = 0 ] && exit 77 || exit 1
}
[ "$(id -u)" = 0 ] || skip "needs root (dpkg -i)"
if dpkg-query -W -f='${Status}' emalive 2>/dev/null | grep -q 'install ok installed'; then
  skip "an emalive package is already installed here; not touching it"
fi
dpkg -i "$deb" >/dev/null || { fail "dpkg -i $deb"; exit 1; }
cleanup() { dpkg --purge emalive >/dev/null 2>&1; }
trap 'cleanup; rm -rf "${tmp:-/nonexistent}"' EXIT
getent passwd emalive >/dev/null || fail "no emalive user after install"
[ "$(stat -c %U /var/lib/emalive 2>/dev/null)" = emalive ] || fail "/var/lib/emalive is not the emalive user's"
pass "dpkg -i: user emalive, /var/lib/emalive"

port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
log=$(mktemp)
# As the service runs it: the installed configuration, the package's user, nothing of the checkout.
(cd / && exec setpriv --reuid=emalive --regid=emalive --init-groups env -u EMALIVE_WEB_ROOT -u EMALIVE_CONFIG_DIR -u EMALIVE_LAYOUT_DIR \
  /usr/bin/emalive serve --config /etc/emalive/emalive.json --port "$port" >"$log" 2>&1) &
pid=$!
healthy=0
for _ in $(seq 1 100); do
  if python3 - "$port" <<'PY' 2>/dev/null; then healthy=1; break; fi
import sys, urllib.request
urllib.request.urlopen(f"http://127.0.0.1:{sys.argv[1]}/healthz", timeout=1)
PY
  sleep 0.1
done
[ $healthy = 1 ] || fail "installed serve did not answer /healthz 200: $(cat "$log")"
page=$(python3 -c "import sys,urllib.request; print(urllib.request.urlopen('http://127.0.0.1:$port/', timeout=2).read().decode())" 2>&1)
cmp -s <(printf '%s\n' "$page") <(cat /usr/share/emalive/web/index.html) ||
  fail "installed serve did not serve /usr/share/emalive/web/index.html at /"
kill -TERM $pid; wait $pid; rc=$?
[ $rc = 0 ] || fail "installed serve exited $rc on SIGTERM: $(cat "$log")"
[ $healthy = 1 ] && pass "installed serve (cwd /, user emalive): /healthz 200, the viewer at /, exit 0 on SIGTERM"
# Layouts by name come from /usr/share/emalive/config/layouts.
known=$(cd / && /usr/bin/emalive serve --layout no-such-layout --port 0 2>&1 || true)
for name in ag501-24 wave-8 wave-16; do
  grep -q "$name" <<<"$known" || fail "installed serve does not know layout $name: $known"
done
pass "layouts by name from the installed config folder"
rm -f "$log"

dpkg --purge emalive >/dev/null || fail "dpkg --purge emalive"
trap 'rm -rf "${tmp:-/nonexistent}"' EXIT
[ ! -e /usr/bin/emalive ] || fail "/usr/bin/emalive left after purge"
[ ! -e /etc/emalive/emalive.json ] || fail "/etc/emalive/emalive.json left after purge"
pass "dpkg --purge"
[ $fails = 0 ] || { echo "$fails failure(s)" >&2; exit 1; }
