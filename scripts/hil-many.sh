#!/usr/bin/env bash
# Several example flight computers against one server (docs/hil.md, "Several flight computers on
# one server"): starts a parasim-server on loopback, then ROUNDS rounds of N flight computers at
# once, and prints each flight's wall time, exit code and step round trips.
#   scripts/hil-many.sh [BUILD_DIR] [N] [ROUNDS] [DOMAIN]      (default: build 3 2 77)
# $PARASIM_SERVER_EXE overrides the server binary (another build's, for an A/B comparison).
# Logs go to $TMPDIR/parasim-hil-many (or /tmp/...).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
n=${2:-3}
rounds=${3:-2}
domain=${4:-77}
logs=${TMPDIR:-/tmp}/parasim-hil-many-$domain
rm -rf "$logs"
mkdir -p "$logs"
server_id="many$$"
"${PARASIM_SERVER_EXE:-$build/server/app/parasim-server}" --loopback --domain "$domain" --server-id "$server_id" \
  --data-dir "" --log-level info >"$logs/server.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true; wait $server 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  grep -q ready "$logs/server.log" && break
  sleep 0.1
done
fc="$build/client_examples/flight_computer"
for r in $(seq "$rounds"); do
  pids=()
  for i in $(seq "$n"); do
    (
      start=$(date +%s.%N)
      set +e
      "$fc" --loopback --domain "$domain" --server "$server_id" --session "r${r}fc$i" \
        --timeout 60 --json >"$logs/r${r}fc$i.json" 2>"$logs/r${r}fc$i.err"
      rc=$?
      end=$(date +%s.%N)
      printf 'round %s fc%s: exit %s, %.1f s wall; %s\n' "$r" "$i" "$rc" \
        "$(echo "$end - $start" | bc)" \
        "$(grep -o '"steps":[0-9]*,"step_p50_us":[0-9.]*,"step_p99_us":[0-9.]*' \
          "$logs/r${r}fc$i.json" || tail -1 "$logs/r${r}fc$i.err")"
    ) &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p"; done
done
