#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, runs every test
# (GoogleTest through CTest, then the Python tests with Debian's /usr/bin/python3).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh"
export AXISBENCH_ROOT="$root"
ctest --test-dir "$build" --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 900
# The codec under libFuzzer + ASan: the corpus, then 20000 mutated inputs (seconds).
bash "$root/scripts/fuzz.sh" --smoke
if compgen -G "$root/tests/python/test_*.py" > /dev/null; then
  AXISBENCH_BINARY="$build/src/app/axisbench" /usr/bin/python3 -m pytest -q "$root/tests/python"
fi
