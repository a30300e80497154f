#!/usr/bin/env bash
# The README's main job: installs what is missing, builds, records a few demonstrations,
# starts the reference policy server, evaluates a small sweep and writes heatmaps and a
# report under results/quickstart/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
out="${QUICKSTART_OUT:-$root/results/quickstart}"
bash "$root/scripts/build.sh"
export AXISBENCH_ROOT="$root"
ab="$build/src/app/axisbench"
mkdir -p "$out"

echo "== robot"
"$ab" info

echo "== views and AxisGuide cues -> $out/views"
"$ab" render --task "$root/tasks/pick_up_bowl.json" --out "$out/views" > /dev/null

echo "== demonstrations -> $out/demos.hdf5"
"$ab" demo --task "$root/tasks/pick_up_bowl.json" --episodes 6 --workers 2 --seed 1 \
  --out "$out/demos.hdf5"
/usr/bin/python3 "$root/scripts/inspect_demos.py" "$out/demos.hdf5" | tail -n 1
"$ab" replay "$out/demos.hdf5" --demo 0

# The reference server picks a free port and prints it.
server_log="$out/server.log"
serve() {
  /usr/bin/python3 "$root/scripts/serve_policy.py" --port 0 "$@" > "$server_log" 2>&1 &
  server_pid=$!
  for _ in $(seq 1 100); do
    url=$(grep -o 'ws://[0-9.:]*' "$server_log" | head -n 1 || true)
    [ -n "$url" ] && return 0
    sleep 0.1
  done
  echo "quickstart: the policy server did not start:"; cat "$server_log"; exit 1
}
trap '[ -n "${server_pid:-}" ] && kill "$server_pid" 2>/dev/null || true' EXIT

sweep="$root/tasks/sweeps/quickstart.json"
task="$root/tasks/pick_up_bowl.json"
for policy in oracle zero; do
  echo "== eval: $policy policy over $(basename "$sweep") -> $out/$policy"
  serve --policy "$policy" --target bowl
  "$ab" eval --task "$task" --sweep "$sweep" --policy "$url" --out "$out/$policy" --workers 2
  kill "$server_pid"; wait "$server_pid" 2>/dev/null || true; server_pid=
done
"$ab" report "$out/zero" --compare "$out/oracle" --out "$out/compare"
echo "== done: $out/oracle/report.html (report.json, heatmap_*.png), $out/compare/compare.html (compare.md)"
cat "$out/compare/compare.md"
