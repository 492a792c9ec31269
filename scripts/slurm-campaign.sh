#!/usr/bin/env bash
# Runs a parasim campaign on a Slurm cluster: one array job of N shards (each
# `parasim campaign --shard K/N` on one node's cores, K read from SLURM_ARRAY_TASK_ID), then one
# merge job that waits for all of them (`parasim campaign --merge`) and writes the whole
# campaign's runs.csv, runs.h5 and summary.md, identical to a run on one machine
# (docs/campaign.md, "On a cluster"). A shard whose runs partly failed still succeeds
# (--failed-runs-ok: the failures are rows of the tables), so that the merge runs.
#
#   scripts/slurm-campaign.sh CAMPAIGN.yaml OUT_DIR SHARDS [sbatch options...]
#   scripts/slurm-campaign.sh --dry-run CAMPAIGN.yaml OUT_DIR SHARDS   (print, submit nothing)
#
# OUT_DIR must be on a file system every node sees; shard K writes OUT_DIR/shard-K. `parasim`
# must be on the nodes' PATH (or set PARASIM). Extra arguments go to both sbatch calls
# (e.g. --partition=compute --time=02:00:00).
set -euo pipefail
dry_run=0
if [[ "${1:-}" == "--dry-run" ]]; then
  dry_run=1
  shift
fi
if [[ $# -lt 3 ]]; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
campaign=$1 out=$2 shards=$3
shift 3
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "slurm-campaign.sh: SHARDS must be a positive integer, got '$shards'" >&2
  exit 2
fi
if [[ ! -f "$campaign" ]]; then
  echo "slurm-campaign.sh: $campaign: no such file" >&2
  exit 2
fi
parasim=${PARASIM:-parasim}
merge_dirs=""
for ((k = 0; k < shards; k++)); do merge_dirs+=" $out/shard-$k"; done

array_script="$parasim campaign $campaign --out $out/shard-\$SLURM_ARRAY_TASK_ID \
--shard SLURM_ARRAY_TASK_ID/$shards --jobs \${SLURM_CPUS_ON_NODE:-1} --failed-runs-ok --quiet"
merge_script="$parasim campaign $campaign --out $out --failed-runs-ok --merge$merge_dirs"

if [[ $dry_run == 1 ]]; then
  echo "sbatch --array=0-$((shards - 1)) --exclusive $* --wrap=\"$array_script\""
  echo "sbatch --dependency=afterok:<array job> $* --wrap=\"$merge_script\""
  exit 0
fi
command -v sbatch > /dev/null || { echo "slurm-campaign.sh: sbatch not found" >&2; exit 2; }
mkdir -p "$out"
array_job=$(sbatch --parsable --array=0-$((shards - 1)) --exclusive "$@" --wrap="$array_script")
merge_job=$(sbatch --parsable --dependency=afterok:"${array_job%%;*}" "$@" --wrap="$merge_script")
echo "array job $array_job ($shards shards), merge job $merge_job: results in $out"
