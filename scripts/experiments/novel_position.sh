#!/usr/bin/env bash
# The paper's novel-position experiment in miniature, as a study on the experiment runner:
#   scripts/experiments/novel_position.sh [--quick] [--dry-run]
# is scripts/experiments/run.py experiments/novel_position.json; that file holds the settings
# (demonstrations, variants, seeds, sweep) and experiments/README.md documents its keys.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
exec /usr/bin/python3 "$root/scripts/experiments/run.py" "$root/experiments/novel_position.json" "$@"
