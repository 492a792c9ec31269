#!/usr/bin/env bash
# Soak: one parasim-server with many real-time sessions for a long time, clients joining and
# leaving, commands at random; reports the server's memory over time, faults, and samples lost
# against the recording policy (docs/recording.md). Not part of the test command.
#
#   scripts/soak.sh [--build DIR] [--duration S] [--sessions N] [--domain D] [--out DIR]
#                   [--seed N] [--time-scale X] [--missions DIR] [--restart] [--no-warm-up]
#
# Defaults: build/, 3600 s, 50 sessions, domain 201, out soak-out/, seed from the clock,
# time scale 1. Every session is a real-time ARD session; a finished one is RESET (a new run).
# Every few seconds one of: GET, PAUSE then RESUME, SET time_scale, SET wind, CHECKPOINT, RESET,
# DELETE and CREATE again (a new run, the id reused), LIST; and subscribers (parasim-ctl sub,
# for 5 to 19 s) come and go, up to 4 at a time. At the end the server is stopped with SIGTERM
# (which closes and fsyncs every recording) and every run's state.csv is checked: its rows one
# sample interval apart in simulated time, none missing (the policy: every sample recorded; a
# clean stop loses nothing).
#
# Warm-up: after the CREATEs, before the first RSS sample, 4,200 LISTs from one raw client
# (tests/integration/command_flood, if built) fill the server's reply writer's history, which
# keeps the last 4,096 replies (docs/transport.md, "Known faults"), with the largest replies
# the soak sends (a LIST of every session): without it the RSS grows through the whole hour as
# the history fills (about 0.4 MiB per 1,000 small replies, more with LISTs among them), and a
# leak would hide in that. A server started again after a wedge (--restart) is warmed up the
# same way. --no-warm-up skips it.
#
# --restart plays the server's supervisor (docs/protocol.md): a server that exits with code 70
# (its transport wedged) is started again on the same data directory, and the sessions it
# offers back are restored from their checkpoints and resumed. The commands that went
# unanswered from the last answered one to the exit are then counted apart, as lost to the
# wedge. PARASIM_SOAK_SERVER names another server executable (a wrapper that exits 70 tries
# this path without a real wedge).
#
# Output in --out: rss.csv (elapsed s, server RSS kB, sessions, commands sent, refused by the
# protocol, unanswered, which server: 0 the first, n the one after the n-th wedge), commands.log, server.log, summary.txt (printed too). Exit 0 if the
# server stayed up (or, with --restart, came back after every wedge), answered every command
# (but those lost to a wedge), no session faulted and no row is missing; 1 otherwise.
set -u

build=build
duration=3600
sessions=50
domain=201
out=soak-out
seed=$(date +%s)
time_scale=1
missions=$(cd "$(dirname "$0")/.." && pwd)/config/missions
restart=no
warm_up=yes
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --sessions) sessions=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --time-scale) time_scale=$2; shift 2 ;;
    --missions) missions=$2; shift 2 ;;
    --restart) restart=yes; shift ;;
    --no-warm-up) warm_up=no; shift ;;
    -h|--help) sed -n '2,36p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

server_exe=${PARASIM_SOAK_SERVER:-$build/server/app/parasim-server}
ctl_exe=$build/client_examples/parasim-ctl
for exe in "$server_exe" "$ctl_exe"; do
  [[ -x $exe ]] || { echo "soak.sh: $exe not built (cmake --build $build)" >&2; exit 2; }
done
rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
RANDOM=$seed
server_id=soak
ctl() { "$ctl_exe" --loopback --domain "$domain" --server "$server_id" --timeout 10 "$@"; }

# The server runs in --out, so that a core dump of it (ulimit -c, a core_pattern without a
# path) lands there, apart from the clients'.
server_exe=$(cd "$(dirname "$server_exe")" && pwd)/$(basename "$server_exe")
start_server() {  # appends to server.log; sets server_pid; 1 if it did not get ready
  local before
  before=$(grep -c "ready" "$out/server.log" 2>/dev/null)
  (cd "$out" && exec "$server_exe" --loopback --domain "$domain" --server-id "$server_id" \
    --data-dir "$out/data" --missions-dir "$missions" --checkpoint-interval 30 \
    --max-sessions $((sessions + 8)) --log-level info >>"$out/server.log" 2>&1) &
  server_pid=$!
  for _ in $(seq 100); do
    (($(grep -c "ready" "$out/server.log") > ${before:-0})) && return 0
    sleep 0.2
  done
  return 1
}
start_server || { echo "soak.sh: the server did not start" >&2; cat "$out/server.log"; exit 1; }

sent=0
refused=0     # answered with an error code (exit 1): the protocol's refusals, e.g. DEPLOY of an
              # open parachute, PAUSE of a finished session
unanswered=0  # no answer in time, or anything else: a fault
unanswered_since_answer=0
lost_to_wedges=0  # with --restart: unanswered from the last answer to a wedged server's exit
restarts=0
command() {  # logs and counts one ctl call
  sent=$((sent + 1))
  ctl "$@" >>"$out/commands.log" 2>&1
  local rc=$?
  case $rc in
    0) unanswered_since_answer=0; echo "$(date +%T) ok $*" >>"$out/commands.log" ;;
    1) unanswered_since_answer=0; refused=$((refused + 1))
       echo "$(date +%T) refused $*" >>"$out/commands.log" ;;
    *) unanswered=$((unanswered + 1)); unanswered_since_answer=$((unanswered_since_answer + 1))
       echo "$(date +%T) UNANSWERED($rc) $*" >>"$out/commands.log" ;;
  esac
}
create() {
  command create --id "s$1" --mission ard --clock realtime --time-scale "$time_scale"
  command start "s$1"
}
for i in $(seq 1 "$sessions"); do create "$i"; done
# A soak of no sessions measures nothing (a mission that does not load, a wrong --missions).
created=$(ctl list 2>/dev/null | tail -n +2 | wc -l)
if ((created < sessions)); then
  echo "soak.sh: $created of $sessions sessions were created ($out/commands.log says why)" >&2
  kill "$server_pid" 2>/dev/null
  wait "$server_pid" 2>/dev/null
  exit 2
fi

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$server_pid/status" 2>/dev/null || echo 0; }
flood_exe=$build/tests/integration/command_flood
warm_up_server() {  # the server now running (the first, or one started again after a wedge)
  [[ $warm_up == yes ]] || return 0
  if [[ -x $flood_exe ]]; then
    echo "soak.sh: warm-up of server $((restarts + 1)): RSS $(rss_kb) kB; $("$flood_exe" "$domain" "$server_id" "soak-warm-up-$restarts" 4200 list 2>&1 | head -c 120); RSS $(rss_kb) kB" | tee -a "$out/warm-up.txt"
  else
    echo "soak.sh: no warm-up ($flood_exe not built): the RSS grows until 4,096 replies were sent" | tee -a "$out/warm-up.txt"
  fi
}
warm_up_server
# server: 0 for the first server, n for the one started after the n-th wedge.
echo "elapsed_s,rss_kB,sessions,commands_sent,refused,unanswered,server" >"$out/rss.csv"
start=$(date +%s)
next_rss=0
subscribers=()
while :; do
  now=$(($(date +%s) - start))
  ((now >= duration)) && break
  if ! kill -0 "$server_pid" 2>/dev/null; then
    wait "$server_pid" 2>/dev/null
    code=$?
    echo "soak.sh: the server died at ${now}s, exit code $code$( ((code == 70)) &&
      echo ' (its transport wedged: docs/protocol.md)')" >&2
    [[ $restart == yes && $code == 70 ]] || break
    restarts=$((restarts + 1))
    lost_to_wedges=$((lost_to_wedges + unanswered_since_answer))
    unanswered=$((unanswered - unanswered_since_answer))
    unanswered_since_answer=0
    echo "$(date +%T) RESTART after exit 70 at ${now}s" >>"$out/commands.log"
    start_server || { echo "soak.sh: the server did not start again" >&2; break; }
    # The sessions come back OFFERED at their last checkpoints: restored PAUSED, then resumed.
    for id in $(ctl list 2>/dev/null | awk '$2 == "OFFERED" {print $1}'); do
      command restore "$id"
      command resume "$id"
    done
    # A session without a checkpoint yet (created less than 30 s before) is created again.
    listed=" $(ctl list 2>/dev/null | awk 'NR > 1 {printf "%s ", $1}')"
    for i in $(seq 1 "$sessions"); do [[ $listed == *" s$i "* ]] || create "$i"; done
    echo "soak.sh: restarted; $(ctl list 2>/dev/null | tail -n +2 | wc -l) sessions" >&2
    warm_up_server
    next_rss=0  # a sample of the new server at once
    continue
  fi
  if ((now >= next_rss)); then
    n=$(ctl list 2>/dev/null | tail -n +2 | wc -l)
    echo "$now,$(rss_kb),$n,$sent,$refused,$unanswered,$restarts" >>"$out/rss.csv"
    next_rss=$((now + 30))
    # Finished sessions start again (a new run).
    for id in $(ctl list 2>/dev/null | awk '$2 == "FINISHED" {print $1}'); do
      command reset "$id"
      command start "$id"
    done
  fi
  # Subscribers come and go.
  alive=()
  for p in "${subscribers[@]}"; do kill -0 "$p" 2>/dev/null && alive+=("$p"); done
  subscribers=("${alive[@]}")
  if ((${#subscribers[@]} < 4)); then
    s=$((RANDOM % sessions + 1))
    # 5 to 19 s: shorter than a participant's lease (Fast DDS' default, 20 s), so that none
    # leaves just as the server checks its lease, the moment of a Fast DDS 2.9 race that aborts
    # the process (docs/transport.md, "Known faults").
    ctl sub "parasim/$server_id/s$s/*" --duration $((5 + RANDOM % 15)) >/dev/null 2>&1 &
    subscribers+=($!)
  fi
  i=$((RANDOM % sessions + 1))
  case $((RANDOM % 9)) in
    0) command get-session "s$i" ;;
    1) command pause "s$i"; sleep 0.$((RANDOM % 9 + 1)); command resume "s$i" ;;
    2) command set "s$i" time_scale "$time_scale" ;;
    3) command set "s$i" wind "$((RANDOM % 21 - 10)),$((RANDOM % 21 - 10))" ;;
    4) command checkpoint "s$i" ;;
    5) command reset "s$i"; command start "s$i" ;;
    6) command delete "s$i"; create "$i" ;;
    7) command list ;;
    8) command deploy "s$i" drogue ;;
  esac
  sleep 1
done
elapsed=$(($(date +%s) - start))
echo "$elapsed,$(rss_kb),$sessions,$sent,$refused,$unanswered,$restarts" >>"$out/rss.csv"
final_list=$(ctl list 2>&1)
for p in "${subscribers[@]}"; do wait "$p" 2>/dev/null; done
server_alive=yes
kill -0 "$server_pid" 2>/dev/null || server_alive=no
kill -TERM "$server_pid" 2>/dev/null
wait "$server_pid"
server_rc=$?

faulted=$(grep -c '"fault"\|,fault,' "$out"/data/*/*/events.csv 2>/dev/null | awk -F: '{s += $2} END {print s + 0}')
# Rows missing against the policy: consecutive rows of a run further apart in simulated time
# than the run's sample interval (the first difference); PAUSE stops simulated time, so a pause
# leaves no gap.
gaps=$(for f in "$out"/data/*/*/state.csv; do
  awk -F, 'NR == 2 {p = $1} NR == 3 {d = $1 - p} NR > 2 {if ($1 - p > d * 1.5 + 1e-9) g += int(($1 - p) / d + 0.5) - 1; p = $1} END {print g + 0}' "$f"
done | awk '{s += $1} END {print s + 0}')
runs=$(ls -d "$out"/data/*/*/ 2>/dev/null | wc -l)
rows=$(cat "$out"/data/*/*/state.csv 2>/dev/null | wc -l)
rss_first=$(awk -F, 'NR == 3 {print $2}' "$out/rss.csv")
rss_min=$(awk -F, 'NR > 2 && ($2 < m || m == "") {m = $2} END {print m}' "$out/rss.csv")
rss_max=$(awk -F, 'NR > 2 && $2 > m {m = $2} END {print m}' "$out/rss.csv")
rss_last=$(tail -1 "$out/rss.csv" | cut -d, -f2)
{
  echo "soak: $sessions real-time sessions (time scale $time_scale), ${elapsed} s, seed $seed"
  echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "server up to the end: $server_alive; exit code after SIGTERM: $server_rc"
  echo "restarts after a wedge (exit 70): $restarts"
  echo "commands: $sent sent, $refused refused by the protocol, $unanswered unanswered (commands.log), $lost_to_wedges lost to wedges"
  echo "server RSS (kB): first sample after 30 s $rss_first, min $rss_min, max $rss_max, last $rss_last"
  # Each server on its own (after a wedge the next starts from nothing): its samples from the
  # second on (the first is taken right after its warm-up), the first, min, max and last.
  awk -F, 'NR > 1 {n[$7]++; if (n[$7] == 2) f[$7] = $2; if (n[$7] >= 2) {l[$7] = $2; t[$7] = $1;
    if (!($7 in lo) || $2 < lo[$7]) lo[$7] = $2; if ($2 > hi[$7]) hi[$7] = $2; if (!($7 in t0)) t0[$7] = $1}}
    END {for (k in n) if (n[k] >= 2) printf "  server %d (%d to %d s): first %d, min %d, max %d, last %d kB\n", k, t0[k], t[k], f[k], lo[k], hi[k], l[k]}' "$out/rss.csv" | sort -n -k2
  echo "sessions faulted (fault events in the recordings): $faulted"
  echo "runs recorded: $runs, rows: $rows, rows missing against the policy: $gaps"
  echo "sessions at the end:"
  echo "$final_list"
} | tee "$out/summary.txt"
[[ $server_alive == yes && $server_rc == 0 && $faulted == 0 && $gaps == 0 && $unanswered == 0 ]]
