# Sourced by the serve test scripts. waitForServePort LOG: waits (up to 10 s) until the `serve`
# writing LOG reports "listening on http://127.0.0.1:PORT/", sets $port; exits 1 with the log
# when it does not.
waitForServePort() {
  port=""
  for _ in $(seq 100); do
    port=$(sed -n 's|.*listening on http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$1")
    [ -n "$port" ] && return 0
    sleep 0.1
  done
  echo "serve did not start:"; cat "$1"; exit 1
}
