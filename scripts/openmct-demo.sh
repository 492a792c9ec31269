#!/usr/bin/env bash
# One command for the ground-display demo (docs/openmct.md): a parasim server, parasim-gateway
# serving the Open MCT app, and an ARD session at real time (or a chosen time scale).
#   scripts/openmct-demo.sh [--build DIR] [--scale X] [--port P] [--domain D] [--network]
#                           [--allow-commands]
# Then open http://127.0.0.1:P/ (default 8080). Ctrl-C stops everything.
# Needs a build (cmake --build DIR) and the app's npm packages (npm ci in client_examples/openmct,
# scripts/setup-debian.sh does both installs).
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
scale=1
port=8080
domain=${PARASIM_DOMAIN:-42}
loopback=(--loopback)
gateway_extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --scale) scale=$2; shift 2 ;;
    --port) port=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --network) loopback=(); shift ;;
    --allow-commands) gateway_extra+=(--allow-commands); shift ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    *) echo "openmct-demo: unknown option $1" >&2; exit 2 ;;
  esac
done
for exe in "$build/server/app/parasim-server" "$build/client_examples/parasim-gateway" \
           "$build/client_examples/parasim-ctl"; do
  [ -x "$exe" ] || { echo "openmct-demo: $exe is missing: build first (cmake --build $build)" >&2; exit 2; }
done
if [ ! -f client_examples/openmct/node_modules/openmct/dist/openmct.js ]; then
  echo "openmct-demo: Open MCT is not installed: (cd client_examples/openmct && npm ci)" >&2
  exit 2
fi
data_dir=$(mktemp -d -t parasim-demo-XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  echo "openmct-demo: stopped (recordings in $data_dir)"
}
trap cleanup EXIT INT TERM

"$build/server/app/parasim-server" "${loopback[@]}" -d "$domain" --data-dir "$data_dir" \
  --log-level warn &
pids+=($!)
sleep 1
"$build/client_examples/parasim-gateway" "${loopback[@]}" --domain "$domain" --port "$port" \
  --www client_examples/openmct --data-dir "$data_dir" "${gateway_extra[@]}" &
pids+=($!)
ctl=("$build/client_examples/parasim-ctl" "${loopback[@]}" --domain "$domain")
"${ctl[@]}" create --mission ard --id ard1 --clock realtime --time-scale "$scale" >/dev/null
"${ctl[@]}" start ard1 >/dev/null
echo "openmct-demo: session ard1 (ARD, real time x$scale) running; open http://127.0.0.1:$port/"
echo "openmct-demo: the descent layout is under parasim > server local > ard1 > ard1 descent"
wait
