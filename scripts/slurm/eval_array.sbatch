#!/usr/bin/env bash
# One shard of an axisbench sweep per Slurm array task. Submit with scripts/slurm/submit_eval.sh,
# which also queues the merge. Settings come from the environment (sbatch --export):
#   TASK, SWEEP    task and sweep files
#   POLICY         ws://HOST:PORT of a policy server every node can reach; if empty, each task
#                  starts scripts/serve_policy.py with SERVER_ARGS (e.g. "--policy zero")
#   OUT            run directory; shard i writes OUT/shard_i
#   AXISBENCH      the axisbench binary (default: build/src/app/axisbench of this checkout)
#   WORKERS        worker processes per task (default 1)
#SBATCH --job-name=axisbench-eval
#SBATCH --cpus-per-task=2
#SBATCH --output=axisbench-eval-%A_%a.log
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
[ -n "${SLURM_SUBMIT_DIR:-}" ] && [ -f "$SLURM_SUBMIT_DIR/scripts/slurm/eval_array.sbatch" ] && root="$SLURM_SUBMIT_DIR"
ab="${AXISBENCH:-$root/build/src/app/axisbench}"
index="${SLURM_ARRAY_TASK_ID:?run as a Slurm array job (or set SLURM_ARRAY_TASK_ID)}"
count="${SLURM_ARRAY_TASK_COUNT:?run as a Slurm array job (or set SLURM_ARRAY_TASK_COUNT)}"
policy="${POLICY:-}"
if [ -z "$policy" ]; then
  log="$(mktemp)"
  # shellcheck disable=SC2086
  /usr/bin/python3 "$root/scripts/serve_policy.py" --port 0 ${SERVER_ARGS:---policy zero} > "$log" 2>&1 &
  server=$!
  trap 'kill $server 2>/dev/null || true; rm -f "$log"' EXIT
  for _ in $(seq 1 100); do
    policy=$(grep -o 'ws://[0-9.:]*' "$log" | head -n 1 || true)
    [ -n "$policy" ] && break
    sleep 0.1
  done
  [ -n "$policy" ] || { cat "$log"; exit 1; }
fi
export AXISBENCH_ROOT="$root"
"$ab" eval --task "$TASK" --sweep "$SWEEP" --policy "$policy" --out "$OUT/shard_$index" \
  --shard "$index/$count" --workers "${WORKERS:-1}" --quiet
