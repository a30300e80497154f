#!/usr/bin/env bash
# The paper's experiment in miniature: does a behaviour-cloning policy that also sees the
# AxisGuide cue reach the bowl at positions no demonstration used?
#
#   scripts/experiments/novel_position.sh
#
# 1. demos: `axisbench demo` of tasks/pick_up_bowl.json from its eight training clusters (the
#    table centre and the gaps between clusters never appear in the data);
# 2. training: scripts/train_bc.py, a baseline (front + wrist RGB) and an AxisGuide policy
#    (RGB + each view's cue, 6 channels) on the same file with the same seeds and
#    hyperparameters, for every seed in $SEEDS;
# 3. evaluation: every checkpoint served by `serve_policy.py --policy bc` on a free port and
#    evaluated over tasks/sweeps/novel_position_grid.json (a 7 x 7 grid over the reachable
#    table, jittered, with the training clusters inside it), plus the privileged oracle as a
#    reference for what the grid allows;
# 4. results/novel_position/: heatmaps per run and pooled per variant, difference heatmaps,
#    summary.md and summary.json (scripts/experiments/summarize_novel_position.py).
# Demos, checkpoints and raw runs go to results/novel_position_work/ (gitignored).
#
# Settings (environment): DEMOS (200), EPOCHS (12), IMAGE_SIZE (64), SEEDS ("0 1 2"),
# SWEEP (tasks/sweeps/novel_position_grid.json), WORKERS (2), NOVEL_OUT, NOVEL_WORK.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${BUILD_DIR:-$root/build}"
ab="${AXISBENCH_BINARY:-$build/src/app/axisbench}"
py=/usr/bin/python3
out="${NOVEL_OUT:-$root/results/novel_position}"
work="${NOVEL_WORK:-$root/results/novel_position_work}"
demos="${DEMOS:-200}"
epochs="${EPOCHS:-12}"
image_size="${IMAGE_SIZE:-64}"
seeds="${SEEDS:-0 1 2}"
sweep="${SWEEP:-$root/tasks/sweeps/novel_position_grid.json}"
workers="${WORKERS:-2}"
task="tasks/pick_up_bowl.json"
export AXISBENCH_ROOT="$root"
cd "$root"  # run configs name the task relative to the repository root

[ -x "$ab" ] || { echo "novel_position: no axisbench binary at $ab (run scripts/build.sh)"; exit 2; }
rm -rf "$work"
mkdir -p "$work"/{models,runs,logs} "$out"
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
start_all=$(now)

echo "== [1/4] demonstrations: $demos episodes of $task -> $work/demos.hdf5"
t=$(now)
"$ab" demo --task "$task" --episodes "$demos" --seed 0 --workers "$workers" \
  --out "$work/demos.hdf5" 2>&1 | tail -n 1
"$py" scripts/inspect_demos.py "$work/demos.hdf5" | tail -n 1
demos_s=$(elapsed "$t")

echo "== [2/4] training: baseline and cue, seeds $seeds, $epochs epochs, ${image_size}px"
t=$(now)
for seed in $seeds; do
  for variant in baseline cue; do
    flag=""; [ "$variant" = cue ] && flag="--cue"
    name="$variant-s$seed"
    "$py" scripts/train_bc.py "$work/demos.hdf5" --out "$work/models/$name.pt" $flag \
      --seed "$seed" --epochs "$epochs" --image-size "$image_size" --cache "$work/cache" \
      2>&1 | tee "$work/logs/train_$name.log" | grep -E "epoch $epochs/|samples/s, final" || true
    [ -f "$work/models/$name.pt" ] || { echo "novel_position: training $name failed:"; \
      tail -n 20 "$work/logs/train_$name.log"; exit 1; }
  done
done
train_s=$(elapsed "$t")

# serve ARGS... : starts serve_policy.py on a free port; sets url and server_pid.
server_pid=
serve() {
  local log="$1"; shift
  "$py" scripts/serve_policy.py --port 0 "$@" > "$log" 2>&1 &
  server_pid=$!
  for _ in $(seq 1 300); do
    url=$(grep -o 'ws://[0-9.:]*' "$log" | head -n 1 || true)
    [ -n "$url" ] && return 0
    kill -0 "$server_pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "novel_position: the policy server did not start:"; cat "$log"; exit 1
}
stop_server() {
  kill "$server_pid" 2>/dev/null || true
  wait "$server_pid" 2>/dev/null || true
  server_pid=
}
trap '[ -n "${server_pid:-}" ] && kill "$server_pid" 2>/dev/null || true' EXIT

echo "== [3/4] evaluation over $(basename "$sweep")"
t=$(now)
"$py" - "$sweep" "$work/oracle_sweep.json" <<'EOF'
import json, sys
sweep = json.load(open(sys.argv[1]))
sweep.setdefault("observation", {})["privileged"] = True
json.dump(sweep, open(sys.argv[2], "w"), indent=1)
EOF
serve "$work/logs/serve_oracle.log" --policy oracle --target bowl
"$ab" eval --task "$task" --sweep "$work/oracle_sweep.json" --policy "$url" \
  --out "$work/runs/oracle" --workers "$workers" --quiet
stop_server
for seed in $seeds; do
  for variant in baseline cue; do
    name="$variant-s$seed"
    serve "$work/logs/serve_$name.log" --policy bc --checkpoint "$work/models/$name.pt"
    "$ab" eval --task "$task" --sweep "$sweep" --policy "$url" --out "$work/runs/$name" \
      --workers "$workers" --quiet
    stop_server
  done
done
eval_s=$(elapsed "$t")

echo "== [4/4] reports and summary -> $out"
t=$(now)
"$py" scripts/experiments/summarize_novel_position.py --work "$work" --out "$out" \
  --binary "$ab" --seeds "$seeds" \
  --setting demos="$demos" --setting epochs="$epochs" --setting image_size="$image_size" \
  --setting sweep="$(realpath --relative-to="$root" "$sweep")" --setting workers="$workers" \
  --timing demos_s="$demos_s" --timing train_s="$train_s" --timing eval_s="$eval_s" \
  --timing start="$start_all"
echo "== done in $(elapsed "$start_all") s (demos $demos_s s, training $train_s s," \
  "evaluation $eval_s s, summary $(elapsed "$t") s)"
cat "$out/summary.md"
