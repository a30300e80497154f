"""The one place that finds the checkout: the resource root (robots/, tasks/, experiments/,
results/) is AXISBENCH_ROOT if set, else the source tree this package sits in (python/axisbench
-> the repository root), as the C++ harness resolves its resources."""

import os
import pathlib

ROOT = pathlib.Path(os.environ.get("AXISBENCH_ROOT")
                    or pathlib.Path(__file__).resolve().parents[2]).resolve()
# The harness binary scripts/build.sh makes; AXISBENCH_BINARY overrides it.
BINARY = pathlib.Path(os.environ.get("AXISBENCH_BINARY") or ROOT / "build/src/app/axisbench")
# Debian's interpreter, which sees Debian's torch, h5py and numpy.
PYTHON = "/usr/bin/python3"
# The executables (thin launchers of this package's modules).
SCRIPTS = ROOT / "scripts"
