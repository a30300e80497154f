#!/usr/bin/python3
"""Soak test of `axisbench eval`: many episodes against the reference server with several
workers, the resident memory (RSS) of every process sampled, then checked:
  - each process's RSS grows by less than --max-growth-pct (default 5 %) after warm-up
    (the first --warmup-frac of the episodes): growth = median RSS over the last 10 % of the
    run / median RSS over the 10 % right after warm-up - 1;
  - every episode of the sweep is recorded exactly once, none with an error.
Prints a table of the figures and PASS or FAIL (exit status 0 or 1).

Usage: scripts/soak.py [--episodes 1000] [--workers 2] [--steps 20] [--out DIR] [--keep]
The coordinator's run: scripts/soak.py --episodes 1000 (about 20000 control steps)."""

import argparse
import json
import os
import pathlib
import site
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package
from axisbench.paths import ROOT  # noqa: E402
from axisbench.serve.launch import ReferenceServer, ServerError  # noqa: E402
SAMPLE_PERIOD_S = 0.5
STARTUP_TIMEOUT_S = 30


def rss_kib(pid):
    """VmRSS of a process in KiB, or None once it is gone."""
    try:
        for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError):
        return None
    return None


def children(pid):
    """Direct children of pid (the eval workers of the eval parent)."""
    out = []
    for task in pathlib.Path(f"/proc/{pid}/task").glob("*/children"):
        try:
            out += [int(c) for c in task.read_text().split()]
        except FileNotFoundError:
            pass
    return out


def count_lines(path):
    try:
        with open(path, "rb") as f:
            return sum(1 for line in f if line.endswith(b"\n"))
    except FileNotFoundError:
        return 0


def make_sweep(path, episodes, steps):
    # A grid of episodes cells over the bench area (cells wrap into rows of at most 50).
    nx = min(episodes, 50)
    ny = -(-episodes // nx)
    sweep = {"name": f"soak_{episodes}", "grid": {"object": "bowl", "center": [0.5, 0.0],
                                                  "extent": [0.3, 0.4], "nx": nx, "ny": ny},
             "azimuth_offsets_deg": [0], "perturbations": [{}], "repeats": 1, "seed": 0,
             "max_steps": steps, "replan_steps": 1}
    path.write_text(json.dumps(sweep))
    return nx * ny


def growth(samples, total, warmup_frac):
    """(baseline KiB, final KiB, peak KiB, growth %) from [(episodes done, rss KiB)]."""
    start = warmup_frac * total
    base = [r for done, r in samples if start <= done < start + 0.1 * total]
    last = [r for done, r in samples if done >= 0.9 * total]
    if not base or not last:
        return None
    b, f = statistics.median(base), statistics.median(last)
    return b, f, max(r for _, r in samples), 100.0 * (f / b - 1.0)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--steps", type=int, default=20, help="control steps per episode")
    p.add_argument("--warmup-frac", type=float, default=0.1)
    p.add_argument("--max-growth-pct", type=float, default=5.0)
    p.add_argument("--binary", default=os.environ.get("AXISBENCH_BINARY",
                                                      str(ROOT / "build/src/app/axisbench")))
    p.add_argument("--task", default=str(ROOT / "tasks/pick_up_bowl.json"))
    p.add_argument("--out", default=None, help="run directory (default: a temporary one)")
    p.add_argument("--keep", action="store_true", help="keep the run directory")
    args = p.parse_args()

    work = pathlib.Path(tempfile.mkdtemp(prefix="axb_soak_"))
    out = pathlib.Path(args.out) if args.out else work / "run"
    total = make_sweep(work / "sweep.json", args.episodes, args.steps)
    try:
        server = ReferenceServer(["--policy", "zero"], log=work / "server.log",
                                 start_timeout_s=STARTUP_TIMEOUT_S)
    except ServerError as e:
        sys.exit(f"soak: {e}")
    samples = {}  # name -> [(episodes done, rss KiB)]
    t0 = time.monotonic()
    try:
        url = server.url
        ev = subprocess.Popen([args.binary, "eval", "--task", args.task, "--sweep",
                               str(work / "sweep.json"), "--policy", url, "--out", str(out),
                               "--workers", str(args.workers), "--quiet"])
        workers = []
        while ev.poll() is None:
            if len(workers) < args.workers:
                workers = sorted(children(ev.pid))
            done = count_lines(out / "episodes.jsonl")
            procs = [("eval parent", ev.pid), ("server", server.proc.pid)]
            procs += [(f"worker {k}", pid) for k, pid in enumerate(workers)]
            for name, pid in procs:
                r = rss_kib(pid)
                if r is not None:
                    samples.setdefault(name, []).append((done, r))
            time.sleep(SAMPLE_PERIOD_S)
        code = ev.returncode
    finally:
        server.stop()
    wall = time.monotonic() - t0

    records = []
    if (out / "episodes.jsonl").exists():
        records = [json.loads(l) for l in (out / "episodes.jsonl").read_text().splitlines() if l]
    indices = [r["index"] for r in records]
    errors = sum(r["error"] is not None for r in records)
    steps = sum(r["steps"] for r in records)
    once = sorted(indices) == list(range(total))
    ok = code == 0 and once and errors == 0
    print(f"soak: {len(records)} episodes recorded ({len(set(indices))} distinct, sweep of {total}), "
          f"{errors} errors, {steps} control steps, {args.workers} workers, {wall:.0f} s, "
          f"eval exit {code}")
    print(f"{'process':<12} {'samples':>7} {'after warm-up MiB':>18} {'end MiB':>8} {'peak MiB':>9} "
          f"{'growth':>8}")
    for name in sorted(samples):
        g = growth(samples[name], total, args.warmup_frac)
        if g is None:
            print(f"{name:<12} {len(samples[name]):>7}  too few samples after warm-up")
            ok = False
            continue
        b, f, peak, pct = g
        flag = "" if pct < args.max_growth_pct else "  over the limit"
        ok = ok and pct < args.max_growth_pct
        print(f"{name:<12} {len(samples[name]):>7} {b / 1024:>18.1f} {f / 1024:>8.1f} "
              f"{peak / 1024:>9.1f} {pct:>7.2f}%{flag}")
    if len([n for n in samples if n.startswith("worker")]) != args.workers:
        print(f"soak: sampled {len([n for n in samples if n.startswith('worker')])} workers, "
              f"expected {args.workers}")
        ok = False
    print(f"soak: {'PASS' if ok else 'FAIL'} (every episode once: {once}; growth limit "
          f"{args.max_growth_pct}% after the first {100 * args.warmup_frac:.0f}% of episodes)")
    if not args.keep:
        shutil.rmtree(work)  # the sweep file, and the run unless --out put it elsewhere
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
