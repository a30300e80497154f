#!/usr/bin/python3
"""The cue gallery: one scene of a task with every built-in cue, front row over wrist row.

    cue_gallery.py [--task tasks/pick_up_bowl.json] [--expert-steps 14] [--size 160]
        [--out results/examples/cue_gallery.png] [--binary build/src/app/axisbench]

Runs `axisbench render --cues <all built-ins> --expert-steps N` into a temporary folder and
tiles front.png, then <view>_<name>.png for axis_cue, axis_overlay, axis_center, axis_raw,
reticle, trace and plucker (its ray directions as colour), each resized to --size pixels and
labelled. Runs with Debian's /usr/bin/python3 (python3-opencv, numpy).
"""

import argparse
import pathlib
import site
import subprocess
import sys
import tempfile

import cv2
import numpy as np

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package
from axisbench.paths import ROOT  # noqa: E402
CUES = ("axis_cue", "axis_overlay", "axis_center", "axis_raw", "reticle", "trace", "plucker")
LABEL_PX = 18  # label strip height


def tile(image, label, size):
    image = cv2.resize(image, (size, size), interpolation=cv2.INTER_AREA)
    strip = np.full((LABEL_PX, size, 3), 255, np.uint8)
    cv2.putText(strip, label, (4, LABEL_PX - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 1,
                cv2.LINE_AA)
    return np.concatenate([strip, image], axis=0)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--task", default=str(ROOT / "tasks/pick_up_bowl.json"))
    p.add_argument("--expert-steps", type=int, default=14)
    p.add_argument("--size", type=int, default=160)
    p.add_argument("--out", default=str(ROOT / "results/examples/cue_gallery.png"))
    p.add_argument("--binary", default=str(ROOT / "build/src/app/axisbench"))
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [args.binary, "render", "--task", args.task, "--cues", ",".join(CUES),
               "--expert-steps", str(args.expert_steps), "--out", tmp]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            print(f"cue_gallery.py: {' '.join(cmd)} failed:\n{proc.stderr}", file=sys.stderr)
            return 1
        rows = []
        for view in ("front", "wrist"):
            tiles = [tile(cv2.imread(f"{tmp}/{view}.png"), f"{view} RGB", args.size)]
            tiles += [tile(cv2.imread(f"{tmp}/{view}_{name}.png"), name, args.size)
                      for name in CUES]
            rows.append(np.concatenate(tiles, axis=1))
        out = pathlib.Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(out), np.concatenate(rows, axis=0))
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
