"""Reruns a study cache's finished BC evaluation stages with `axisbench eval --batch K`, as the
study runner serves them (serve_policy.py --policy bc --batch-invariant [--max-batch K]), into
--out; prints each stage's evaluation wall time and how many episode outcomes (success, steps)
differ from the cached run. What it measures: the evaluation's cost by batch size on this
machine, and that the outcomes do not depend on it (issue 22).

    scripts/experiments/rerun_evals.py --cache results/.cache --batch 8 --out /tmp/rerun_8
"""

import argparse
import json
import pathlib
import re
import shutil
import subprocess
import sys
import time

from axisbench.paths import BINARY, ROOT
from axisbench.serve.launch import ReferenceServer


def outcomes(run_dir):
    lines = (run_dir / "episodes.jsonl").read_text().splitlines()
    return {r["index"]: (r["success"], r["steps"]) for r in map(json.loads, lines)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cache", type=pathlib.Path, default=ROOT / "results" / ".cache")
    p.add_argument("--batch", type=int, default=1)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=pathlib.Path, required=True)
    p.add_argument("--binary", default=str(BINARY))
    p.add_argument("--stages", type=int, default=None, metavar="N", help="only the first N")
    args = p.parse_args(argv)
    total, moved, episodes, ran = 0.0, 0, 0, 0
    for stage in sorted((args.cache / "runs").iterdir()):
        if args.stages is not None and ran >= args.stages:
            break
        done = json.loads((stage / "done.json").read_text())
        meta = done["meta"]
        if meta.get("seed") is None:  # a reference server's run, not a trained model's
            continue
        model = args.cache / "models" / meta["model"]
        facts = json.loads((model / "model.json").read_text())
        if facts.get("policy", "bc") != "bc" or done.get("model_file", "model.pt") != "model.pt":
            continue  # Diffusion Policy or a snapshot: not what this measures
        cues = re.findall(r"--cues (\S+)", (stage / "log.txt").read_text().splitlines()[0])
        server_args = ["--policy", "bc", "--checkpoint",
                       str(model / "model.pt"), "--batch-invariant"]
        if args.batch > 1:
            server_args += ["--max-batch", str(args.batch)]
        out = args.out / stage.name
        shutil.rmtree(out, ignore_errors=True)
        out.mkdir(parents=True)
        with ReferenceServer(server_args, out / "serve.log") as server:
            start = time.monotonic()
            subprocess.run([args.binary, "eval", "--task", str(ROOT / meta["task"]),
                            "--sweep", str(stage / "sweep.json"), "--policy", server.url,
                            "--out", str(out / "run"), "--workers", str(args.workers),
                            "--batch", str(args.batch), "--quiet"] +
                           (["--cues", cues[0]] if cues else []), check=True, capture_output=True)
            wall = time.monotonic() - start
        before, after = outcomes(stage / "run"), outcomes(out / "run")
        differ = sum(before[i] != after.get(i) for i in before)
        total, moved, episodes = total + wall, moved + differ, episodes + len(before)
        ran += 1
        print(f"{meta['variant']} seed {meta['seed']}: {wall:.1f} s, {differ} of {len(before)} "
              f"outcomes differ from the cached run", flush=True)
    if episodes == 0:
        print("rerun_evals: no BC evaluation stages in the cache", file=sys.stderr)
        return 1
    print(f"batch {args.batch}: {total:.1f} s for {episodes} episodes "
          f"({episodes / total * 60:.1f} episodes/min); {moved} outcomes moved")
    return 0
