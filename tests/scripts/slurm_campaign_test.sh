#!/usr/bin/env bash
# scripts/slurm-campaign.sh against a real one-node Slurm cluster: writes a slurm.conf for this
# host into a temporary folder, starts munged, slurmctld and slurmd there (their own socket, ports,
# state and logs; nothing of the system's is used or changed), submits a small campaign as an
# array of 4 shards and the merge job that depends on it, waits for them, and compares the merged
# runs.csv, runs.h5 and summary.md with those of a single-process run, byte for byte.
#   tests/scripts/slurm_campaign_test.sh PARASIM SOURCE_DIR
# Exits 77 (ctest: skipped) with the reason when Slurm or MUNGE is not installed
# (scripts/setup-debian.sh installs slurm-wlm and munge), when not run as root (slurmd starts
# jobs as their user), or when the daemons do not start; 0 when the tables match; 1 otherwise.
set -euo pipefail
parasim=$(realpath "$1")
source_dir=$(realpath "$2")
shards=4

skip() {
  echo "SKIPPED: $*"
  exit 77
}
for tool in munged mungekey slurmctld slurmd sbatch scontrol squeue scancel; do
  command -v "$tool" > /dev/null ||
    skip "'$tool' not found: install Debian's slurm-wlm and munge (scripts/setup-debian.sh)"
done
[[ $(id -u) == 0 ]] || skip "slurmd must run as root to start jobs as their user"

work=$(mktemp -d /tmp/parasim-slurm.XXXXXX)
chmod 700 "$work"
slurm_pids=()
munged_pid=""
jobs_submitted=()
cleanup() {
  set +e
  if [[ ${#jobs_submitted[@]} -gt 0 ]]; then scancel "${jobs_submitted[@]}" 2> /dev/null; fi
  # slurmd, then slurmctld: SIGTERM (each shuts down cleanly on it), SIGKILL if still there
  # after 10 s; munged last.
  for ((i = ${#slurm_pids[@]} - 1; i >= 0; i--)); do
    pid=${slurm_pids[i]}
    kill "$pid" 2> /dev/null
    for _ in $(seq 100); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2> /dev/null
    wait "$pid" 2> /dev/null
  done
  if [[ -n $munged_pid ]]; then
    kill "$munged_pid" 2> /dev/null
    wait "$munged_pid" 2> /dev/null
  fi
  rm -rf "$work"
}
trap cleanup EXIT
# The logs, when something goes wrong.
show_logs() {
  for log in "$work"/munge/munged.log "$work"/log/*.log "$work"/out/*.out; do
    [[ -f $log ]] && { echo "--- $log"; tail -n 20 "$log"; }
  done
}
# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
  local seconds=$1
  shift
  local deadline=$((SECONDS + seconds))
  until "$@" > /dev/null 2>&1; do
    ((SECONDS < deadline)) || return 1
    sleep 0.5
  done
}

# MUNGE: a key of its own, its socket in the work folder.
mkdir -p "$work/munge" "$work/state" "$work/spool/slurmd-parasimnode" "$work/log" "$work/out"
chmod 700 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" > /dev/null
munged --foreground --force --socket="$work/munge/munge.sock" \
  --key-file="$work/munge/munge.key" --log-file="$work/munge/munged.log" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" 2> /dev/null &
munged_pid=$!
# `munge -n | unmunge`: a credential made and checked through the socket.
munge_ok() { munge -n -S "$work/munge/munge.sock" | unmunge -S "$work/munge/munge.sock"; }
wait_for 10 munge_ok || { show_logs; skip "munged did not start (log above)"; }

# Two free TCP ports on the loopback for slurmctld and slurmd.
read -r ctld_port slurmd_port < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
host=$(hostname -s)
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" << EOF
# One node, this host, on the loopback; made by tests/scripts/slurm_campaign_test.sh.
ClusterName=parasimtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool/slurmd-%n
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd-%n.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
# The builtin scheduler starts a job as soon as the one before it ends (no backfill pass).
SchedulerType=sched/builtin
SchedulerParameters=sched_min_interval=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
InactiveLimit=0
MinJobAge=600
KillWait=5
NodeName=parasimnode NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=parasimnode Default=YES MaxTime=10 State=UP
EOF
slurmctld -D -f "$SLURM_CONF" > "$work/log/slurmctld.stderr" 2>&1 &
slurm_pids+=($!)
slurmd -D -f "$SLURM_CONF" -N parasimnode > "$work/log/slurmd.stderr" 2>&1 &
slurm_pids+=($!)
node_idle() { [[ $(sinfo -h -n parasimnode -o %t) == idle ]]; }
wait_for 30 node_idle || { show_logs; skip "slurmctld and slurmd did not bring the node up (logs above)"; }
echo "[$SECONDS s] one-node Slurm up: slurmctld on 127.0.0.1:$ctld_port, slurmd on :$slurmd_port"

# A small campaign: the ballistic check mission, 8 runs, two dispersions; a negative mass fails
# some runs (the mission loader refuses it), which must not stop the shards or the merge.
cat > "$work/campaign.yaml" << EOF
mission: $source_dir/config/missions/ballistic.yaml
runs: 8
seed: 1999
dispersions:
  - {path: vehicle.mass.mass_kg, choice: {values: [80, 100, 120, -1]}}
  - {path: initial_state.flight_path_angle_deg, uniform: {min: 5, max: 15}}
EOF
cd "$work"
status=0
"$parasim" campaign campaign.yaml --out single --jobs 2 --quiet || status=$?
[[ $status == 3 ]] || { echo "FAIL: the single-process run exited $status, expected 3"; exit 1; }
failed=$(grep -c '"failed: ' single/runs.csv || true)
[[ $failed -ge 1 && $failed -lt 8 ]] ||
  { echo "FAIL: $failed of 8 runs failed in the single-process run, expected some"; exit 1; }

submitted=$(PARASIM=$parasim "$source_dir/scripts/slurm-campaign.sh" campaign.yaml cluster \
  "$shards" --output="$work/out/slurm-%A_%a.out")
echo "[$SECONDS s] $submitted"
array_job=$(sed -n 's/^array job \([0-9]*\) .*/\1/p' <<< "$submitted")
merge_job=$(sed -n 's/.*merge job \([0-9]*\):.*/\1/p' <<< "$submitted")
[[ -n $array_job && -n $merge_job ]] || { echo "FAIL: no job ids in the script's output"; exit 1; }
jobs_submitted=("$array_job" "$merge_job")
state_of() { scontrol -o show job "$1" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u; }
# Ended, or never to start (a shard failed: its dependency cannot be met).
merge_done() {
  [[ $(state_of "$merge_job") =~ ^(COMPLETED|FAILED|CANCELLED|TIMEOUT)$ ]] ||
    scontrol -o show job "$merge_job" | grep -q 'Reason=DependencyNeverSatisfied'
}
wait_for 180 merge_done || { show_logs; echo "FAIL: the merge job did not end within 180 s"; exit 1; }
jobs_submitted=()  # nothing left to cancel

echo "[$SECONDS s] the merge job ended"
fail=0
# Every array task and the merge completed, the merge after the last task ended.
[[ $(state_of "$array_job") == COMPLETED ]] ||
  { echo "FAIL: array tasks ended $(state_of "$array_job" | tr '\n' ' ')"; fail=1; }
[[ $(state_of "$merge_job") == COMPLETED ]] ||
  { echo "FAIL: merge job ended $(state_of "$merge_job")"; fail=1; }
tasks=$(scontrol -o show job "$array_job" | grep -c 'ArrayTaskId=')
[[ $tasks == "$shards" ]] || { echo "FAIL: $tasks array tasks, expected $shards"; fail=1; }
last_end=$(scontrol -o show job "$array_job" | sed -n 's/.*EndTime=\([^ ]*\).*/\1/p' | sort | tail -1)
merge_start=$(scontrol -o show job "$merge_job" | sed -n 's/.*StartTime=\([^ ]*\).*/\1/p')
[[ ! $merge_start < $last_end ]] ||
  { echo "FAIL: the merge started at $merge_start, before the last shard ended ($last_end)"; fail=1; }
for ((k = 0; k < shards; k++)); do
  rows=$(($(wc -l < "cluster/shard-$k/runs.csv") - 1))
  [[ $rows == 2 ]] || { echo "FAIL: shard $k has $rows runs, expected 2"; fail=1; }
done
echo "$failed of 8 runs failed (negative mass), in both"
for table in runs.csv runs.h5 summary.md; do
  if cmp -s "single/$table" "cluster/$table"; then
    echo "ok: cluster/$table is byte for byte single/$table"
  else
    echo "FAIL: cluster/$table differs from single/$table"
    fail=1
  fi
done
if [[ $fail != 0 ]]; then
  show_logs
  exit 1
fi
echo "PASSED: the 4-shard Slurm campaign merged into the single-process tables"
