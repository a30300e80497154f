#!/usr/bin/env bash
# Submits a sweep as a Slurm job array of N shards, then a job that merges them with
# `axisbench report` into OUT/merged once every shard succeeded (if one fails or is cancelled,
# Slurm cancels the merge; submitting again with the same OUT resumes every shard and merges).
# Usage: scripts/slurm/submit_eval.sh N TASK SWEEP OUT [POLICY_URL]
# Environment: SERVER_ARGS (per-task reference server when no POLICY_URL), WORKERS,
# CPUS_PER_TASK (default 2), EVAL_ARGS, AXISBENCH (the binary), and sbatch's own SBATCH_*
# variables (SBATCH_PARTITION, SBATCH_TIMELIMIT, SBATCH_ACCOUNT, ...).
# Shard logs: OUT/logs/eval_<array>_<i>.log; the merge's: OUT/logs/report_<job>.log.
# Prints the job ids as its last line: "submitted array <id> (N shards), merge <id> -> OUT/merged".
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: $0 N TASK SWEEP OUT [POLICY_URL]" >&2; exit 2; }
n=$1 policy=${5:-}
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "$0: N must be a positive integer, not '$n'" >&2; exit 2; }
for f in "$2" "$3"; do [ -f "$f" ] || { echo "$0: $f: no such file" >&2; exit 2; }; done
# Jobs run elsewhere (another node, another working directory): pass absolute paths.
task=$(realpath "$2") sweep=$(realpath "$3")
mkdir -p "$4/logs"
out=$(realpath "$4")
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
ab=$(realpath "${AXISBENCH:-$root/build/src/app/axisbench}")
[ -x "$ab" ] || { echo "$0: $ab: not an executable (build first)" >&2; exit 2; }
array=$(sbatch --parsable --array=0-$((n - 1)) --cpus-per-task="${CPUS_PER_TASK:-2}" \
  --output="$out/logs/eval_%A_%a.log" --chdir="$out" \
  --export=ALL,TASK="$task",SWEEP="$sweep",OUT="$out",POLICY="$policy",AXISBENCH="$ab",AXISBENCH_ROOT="$root" \
  "$root/scripts/slurm/eval_array.sbatch")
array=${array%%;*}  # --parsable prints "id[;cluster]"
merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
  --job-name=axisbench-report --output="$out/logs/report_%j.log" --chdir="$out" \
  --export=ALL,AXISBENCH_ROOT="$root" \
  --wrap="'$ab' report '$out'/shard_* --out '$out/merged'")
merge=${merge%%;*}
echo "submitted array $array ($n shards), merge $merge -> $out/merged"
