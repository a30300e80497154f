#!/usr/bin/env bash
# Submits a sweep as a Slurm job array of N shards, then a job that merges them with
# `axisbench report` once all succeed.
# Usage: scripts/slurm/submit_eval.sh N TASK SWEEP OUT [POLICY_URL]
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: $0 N TASK SWEEP OUT [POLICY_URL]" >&2; exit 2; }
n=$1 task=$2 sweep=$3 out=$4 policy=${5:-}
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
ab="${AXISBENCH:-$root/build/src/app/axisbench}"
mkdir -p "$out"
array=$(sbatch --parsable --array=0-$((n - 1)) \
  --export=ALL,TASK="$task",SWEEP="$sweep",OUT="$out",POLICY="$policy",AXISBENCH="$ab" \
  "$root/scripts/slurm/eval_array.sbatch")
sbatch --dependency=afterok:"$array" --job-name=axisbench-report --output="$out/report-%j.log" \
  --wrap="AXISBENCH_ROOT='$root' '$ab' report '$out'/shard_* --out '$out/merged'"
echo "submitted array $array ($n shards) and the merge into $out/merged"
