"""The one place that finds the checkout: the resource root (robots/, tasks/, experiments/,
results/) is AXISBENCH_ROOT if set, else the source tree this package sits in (python/axisbench
-> the repository root), as the C++ harness resolves its resources."""

import os
import pathlib

ROOT = pathlib.Path(os.environ.get("AXISBENCH_ROOT")
                    or pathlib.Path(__file__).resolve().parents[2]).resolve()
# The harness binary scripts/build.sh makes; AXISBENCH_BINARY overrides it.
BINARY = pathlib.Path(os.environ.get("AXISBENCH_BINARY") or ROOT / "build/src/app/axisbench")
# The compiled module (axisbench._native) the same build makes beside the binary:
# <build>/python/axisbench/; AXISBENCH_NATIVE_DIR overrides it.
# (The binary's link resolved: a copy of the checkout whose build/ links to the real binary finds
# the real build's module.)
NATIVE_DIR = pathlib.Path(os.environ.get("AXISBENCH_NATIVE_DIR")
                          or BINARY.resolve().parents[2] / "python/axisbench")
# Debian's interpreter, which sees Debian's torch, h5py and numpy.
PYTHON = "/usr/bin/python3"
# The executables (thin launchers of this package's modules).
SCRIPTS = ROOT / "scripts"
# What the study runner writes into each finished stage's folder, <cache>/<kind>/<key>/.
STAGE_RECORD = "done.json"
OUTSIDE_NOTE = "(outside the checkout and the study cache: the file name only)"


def portable(path) -> str:
    """How a file is named in what travels (metadata, summaries, committed results): never by
    this machine's absolute path. A file in a study runner's stage (a folder holding
    STAGE_RECORD, wherever the cache is) by the stage's kind and cache key,
    "models/<key>/model.pt"; else a file in the checkout relative to ROOT; else its name and
    OUTSIDE_NOTE. A relative `path` is the working directory's."""
    p = pathlib.Path(path).resolve()
    for stage in p.parents:
        if (stage / STAGE_RECORD).is_file() and len(stage.parents) >= 2:
            return str(p.relative_to(stage.parent.parent))
    if p.is_relative_to(ROOT):
        return str(p.relative_to(ROOT))
    return f"{p.name} {OUTSIDE_NOTE}"
