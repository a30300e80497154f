#!/usr/bin/env bash
# The README's main job: installs what is missing, builds, and runs the pipeline end to end.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh"
export AXISBENCH_ROOT="$root"
ab="$build/src/app/axisbench"
"$ab" info
"$ab" grasp-demo --object box
"$ab" grasp-demo --object cylinder
"$ab" bench physics
LP_NUM_THREADS=1 "$ab" bench render
"$ab" bench policy
