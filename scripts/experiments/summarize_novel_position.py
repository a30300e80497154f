#!/usr/bin/python3
"""Summarises scripts/experiments/novel_position.sh: success inside the training spawn regions
vs at novel positions for the baseline and the AxisGuide (cue) policies, per training seed and
pooled over seeds, with 95% Wilson intervals; heatmaps and difference heatmaps through
`axisbench report`.

    summarize_novel_position.py --work DIR --out DIR --binary AXISBENCH --seeds "0 1 2"
        [--setting KEY=VALUE ...] [--timing KEY=SECONDS ...]

Reads DIR/runs/<variant>-s<seed>/ (and runs/oracle/, the privileged reference), the training
logs DIR/logs/train_*.log and the server logs DIR/logs/serve_*.log. Writes to --out (after
removing the PNGs and summary files a previous run left there):
  summary.md, summary.json, summary.html (the summary as one page, its figures embedded)
  heatmap_<variant>_s<seed>.png   success per grid cell of each run
  heatmap_<variant>_pooled.png    the seeds of a variant pooled
  heatmap_oracle.png              the privileged oracle
  compare_pooled.png              cue minus baseline, pooled over seeds
  compare_s<seed>.png             cue minus baseline, per seed
Episodes that ended in an error are left out of every rate (as report.json does) and counted.
"""

import argparse
import json
import math
import pathlib
import re
import shutil
import statistics
import subprocess
import sys
import time

VARIANTS = ("baseline", "cue")
LABELS = {"baseline": "baseline (RGB)", "cue": "AxisGuide (RGB + cue)", "oracle": "oracle"}
SPLITS = ("in_distribution", "novel", "novel_interior", "novel_exterior", "overall")
SPLIT_NAMES = {"in_distribution": "in training regions", "novel": "novel positions",
               "novel_interior": "novel, between the regions",
               "novel_exterior": "novel, beyond the regions", "overall": "overall"}
Z95 = 1.959963984540054


def wilson95(k, n):
    if n == 0:
        return [0.0, 1.0]
    p = k / n
    denom = 1 + Z95 ** 2 / n
    centre = (p + Z95 ** 2 / (2 * n)) / denom
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95 ** 2 / (4 * n * n)) / denom
    return [max(0.0, centre - half), min(1.0, centre + half)]


def read_episodes(run):
    path = run / "episodes.jsonl"
    if not path.exists():
        raise SystemExit(f"summarize: {path} is missing")
    by_index = {}
    for line in path.read_text().splitlines():
        if line.strip():
            rec = json.loads(line)
            old = by_index.get(rec["index"])
            if old is None or (old["error"] is not None and rec["error"] is None):
                by_index[rec["index"]] = rec
    return [by_index[i] for i in sorted(by_index)]


def region_box(config):
    """The bounding box (min xy, max xy) of the moved object's training spawn regions."""
    path = pathlib.Path(config["task_file"])
    if not path.is_absolute():  # run configs name it relative to the repository root
        path = pathlib.Path(__file__).resolve().parents[2] / path
    task = json.loads(path.read_text())
    obj = next(o for o in task["objects"] if o["name"] == config["sweep"]["grid"]["object"])
    regions = obj["spawn"]["regions"]
    lo = [min(r["center"][i] - r.get("extent", [0, 0])[i] / 2 for r in regions) for i in (0, 1)]
    hi = [max(r["center"][i] + r.get("extent", [0, 0])[i] / 2 for r in regions) for i in (0, 1)]
    return lo, hi


def in_split(e, split, box):
    if split == "overall":
        return True
    if split == "in_distribution":
        return e["in_distribution"]
    if e["in_distribution"]:
        return False
    if split == "novel":
        return True
    inside = all(box[0][i] <= e["xy"][i] <= box[1][i] for i in (0, 1))
    return inside if split == "novel_interior" else not inside


BOX = None  # set in main: the training regions' bounding box


def tally(episodes):
    out = {}
    ok = [e for e in episodes if e["error"] is None]
    for split in SPLITS:
        sel = [e for e in ok if in_split(e, split, BOX)]
        k, n = sum(bool(e["success"]) for e in sel), len(sel)
        out[split] = {"successes": k, "episodes": n, "success_rate": k / n if n else 0.0,
                      "wilson95": wilson95(k, n)}
    out["errors"] = len(episodes) - len(ok)
    return out


def spread(rates):
    return {"per_seed": rates, "mean": statistics.fmean(rates) if rates else 0.0,
            "std": statistics.stdev(rates) if len(rates) > 1 else 0.0,
            "min": min(rates) if rates else 0.0, "max": max(rates) if rates else 0.0}


def relabel_run(src_runs, dest, label, binary, repeats_factor=1):
    """A run directory holding src_runs' episodes (re-indexed one run after another) under a
    readable policy label, reported by `axisbench report`; returns dest."""
    config = json.loads((src_runs[0] / "config.json").read_text())
    config["policy"] = label
    sweep = config["sweep"]
    per_run = (sweep["grid"]["nx"] * sweep["grid"]["ny"] * sweep["repeats"] *
               len(sweep["azimuth_offsets_deg"]) * len(sweep["perturbations"]))
    sweep["repeats"] *= repeats_factor
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    (dest / "config.json").write_text(json.dumps(config, indent=2))
    with open(dest / "episodes.jsonl", "w") as f:
        for r, run in enumerate(src_runs):
            for e in read_episodes(run):
                e = dict(e, index=r * per_run + e["index"])
                f.write(json.dumps(e) + "\n")
    subprocess.run([binary, "report", str(dest)], check=True, stdout=subprocess.DEVNULL)
    return dest


def compare(binary, a, b, dest):
    subprocess.run([binary, "report", str(a), "--compare", str(b), "--out", str(dest)],
                   check=True, stdout=subprocess.DEVNULL)
    return dest


def copy_png(src_dir, prefix, dest):
    pngs = sorted(src_dir.glob(f"{prefix}_*.png"))
    if len(pngs) != 1:
        raise SystemExit(f"summarize: expected one {prefix}_*.png in {src_dir}, found {len(pngs)}")
    shutil.copyfile(pngs[0], dest)
    return dest.name


def train_facts(log):
    text = log.read_text() if log.exists() else ""
    m = re.search(r"(\d+) parameters, (\d+) epochs in ([\d.]+) s, (\d+) training samples/s, "
                  r"final loss ([\d.]+)", text)
    n = re.search(r"(\d+) demos, (\d+) samples", text)
    if not m:
        return {}
    return {"parameters": int(m[1]), "epochs": int(m[2]), "train_s": float(m[3]),
            "samples_per_s": int(m[4]), "final_loss": float(m[5]),
            "samples": int(n[2]) if n else None}


def serve_facts(log):
    text = log.read_text() if log.exists() else ""
    m = re.search(r"(\d+) queries, inference \(preprocessing \+ forward\) median ([\d.]+) ms, "
                  r"p90 ([\d.]+) ms", text)
    return {"queries": int(m[1]), "infer_ms_p50": float(m[2]), "infer_ms_p90": float(m[3])} \
        if m else {}


def latency_p50(episodes):
    values = [e["latency_ms"]["p50"] for e in episodes if e.get("latency_ms")]
    return statistics.median(values) if values else None


def pct(x):
    return f"{100 * x:.1f}%"


def cell(t):
    lo, hi = t["wilson95"]
    return f"{t['successes']}/{t['episodes']} = {pct(t['success_rate'])} [{pct(lo)}, {pct(hi)}]"


def figure_caption(png):
    """A caption for one of the PNGs this script writes."""
    stem = png.removesuffix(".png")
    if stem == "heatmap_oracle":
        return "success per cell: the privileged oracle"
    kind, rest = stem.split("_", 1)
    if kind == "compare":
        return "cue minus baseline, " + ("pooled over seeds" if rest == "pooled" else f"seed {rest[1:]}")
    variant, which = rest.rsplit("_", 1)
    return (f"success per cell: {LABELS[variant]}, "
            + ("seeds pooled" if which == "pooled" else f"seed {which[1:]}"))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--work", required=True, type=pathlib.Path)
    p.add_argument("--out", required=True, type=pathlib.Path)
    p.add_argument("--binary", required=True)
    p.add_argument("--seeds", required=True, help="space-separated training seeds")
    p.add_argument("--setting", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--timing", action="append", default=[], metavar="KEY=SECONDS")
    args = p.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split()]
    settings = dict(s.split("=", 1) for s in args.setting)
    timings = {k: float(v) for k, v in (t.split("=", 1) for t in args.timing)}
    runs, reports = args.work / "runs", args.work / "reports"
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    for old in list(out.glob("*.png")) + [out / f"summary.{e}" for e in ("md", "json", "html")]:
        old.unlink(missing_ok=True)

    global BOX
    BOX = region_box(json.loads((runs / f"baseline-s{seeds[0]}" / "config.json").read_text()))
    result = {"settings": settings, "seeds": seeds, "variants": {}, "pngs": [],
              "training_regions_bounding_box": {"min_xy": BOX[0], "max_xy": BOX[1]}}
    for variant in VARIANTS:
        per_seed = {}
        for seed in seeds:
            name = f"{variant}-s{seed}"
            episodes = read_episodes(runs / name)
            per_seed[seed] = {"counts": tally(episodes),
                              "train": train_facts(args.work / "logs" / f"train_{name}.log"),
                              "serve": serve_facts(args.work / "logs" / f"serve_{name}.log"),
                              "client_latency_ms_p50": latency_p50(episodes)}
            d = relabel_run([runs / name], reports / name, f"bc {variant} seed {seed}",
                            args.binary)
            result["pngs"].append(copy_png(d, "heatmap", out / f"heatmap_{variant}_s{seed}.png"))
        pooled = relabel_run([runs / f"{variant}-s{s}" for s in seeds], reports / f"{variant}_pooled",
                             f"bc {variant}, {len(seeds)} seeds pooled", args.binary, len(seeds))
        result["pngs"].append(copy_png(pooled, "heatmap", out / f"heatmap_{variant}_pooled.png"))
        result["variants"][variant] = {
            "label": LABELS[variant],
            "pooled": tally(read_episodes(pooled)),
            "spread": {split: spread([per_seed[s]["counts"][split]["success_rate"] for s in seeds])
                       for split in SPLITS},
            "per_seed": {str(s): v for s, v in per_seed.items()},
        }
    for seed in seeds:
        d = compare(args.binary, reports / f"baseline-s{seed}", reports / f"cue-s{seed}",
                    reports / f"compare_s{seed}")
        result["pngs"].append(copy_png(d, "compare", out / f"compare_s{seed}.png"))
    d = compare(args.binary, reports / "baseline_pooled", reports / "cue_pooled",
                reports / "compare_pooled")
    result["pngs"].append(copy_png(d, "compare", out / "compare_pooled.png"))
    if (runs / "oracle").exists():
        d = relabel_run([runs / "oracle"], reports / "oracle", "oracle (privileged)", args.binary)
        result["pngs"].append(copy_png(d, "heatmap", out / "heatmap_oracle.png"))
        result["oracle"] = tally(read_episodes(runs / "oracle"))

    base, cue = result["variants"]["baseline"], result["variants"]["cue"]
    result["difference_pp"] = {
        split: {"pooled": 100 * (cue["pooled"][split]["success_rate"] -
                                 base["pooled"][split]["success_rate"]),
                "per_seed": [100 * (cue["per_seed"][str(s)]["counts"][split]["success_rate"] -
                                    base["per_seed"][str(s)]["counts"][split]["success_rate"])
                             for s in seeds]}
        for split in SPLITS}
    if "start" in timings:
        timings["total_s"] = time.time() - timings.pop("start")
    result["timings_s"] = timings
    all_runs = [v["per_seed"][str(s)] for v in (base, cue) for s in seeds]
    sps = [r["train"].get("samples_per_s") for r in all_runs if r["train"]]
    inf = [r["serve"].get("infer_ms_p50") for r in all_runs if r["serve"]]
    result["cost"] = {
        "training_samples_per_s": {"baseline": [base["per_seed"][str(s)]["train"].get("samples_per_s")
                                                for s in seeds],
                                   "cue": [cue["per_seed"][str(s)]["train"].get("samples_per_s")
                                           for s in seeds]},
        "inference_ms_p50": {"baseline": [base["per_seed"][str(s)]["serve"].get("infer_ms_p50")
                                          for s in seeds],
                             "cue": [cue["per_seed"][str(s)]["serve"].get("infer_ms_p50")
                                     for s in seeds]},
        "client_query_ms_p50": {v: [result["variants"][v]["per_seed"][str(s)]["client_latency_ms_p50"]
                                    for s in seeds] for v in VARIANTS},
    }
    (out / "summary.json").write_text(json.dumps(result, indent=2) + "\n")

    # markdown
    lines = ["# Novel-position experiment: behaviour cloning with and without AxisGuide", ""]
    lines += [f"Settings: " + ", ".join(f"{k} {v}" for k, v in settings.items()) +
              f", training seeds {' '.join(map(str, seeds))}. Rates leave out episodes that "
              "ended in an error (" + ", ".join(
                  f"{LABELS[v]} {result['variants'][v]['pooled']['errors']}" for v in VARIANTS) +
              "). Brackets: 95% Wilson intervals.", ""]
    lo, hi = BOX
    lines += ["## Pooled over seeds", "",
              f"Novel positions split into those between the regions (inside their bounding box, "
              f"x {lo[0]:.2f}..{hi[0]:.2f} m, y {lo[1]:.2f}..{hi[1]:.2f} m: interpolation) and "
              "those beyond it (extrapolation).", "",
              "| policy | " + " | ".join(SPLIT_NAMES[s] for s in SPLITS) + " |",
              "| --- |" + " --- |" * len(SPLITS)]
    rows = [(LABELS[v], result["variants"][v]["pooled"]) for v in VARIANTS]
    if "oracle" in result:
        rows.append(("oracle (privileged object pose; reference)", result["oracle"]))
    for label, t in rows:
        lines.append(f"| {label} | " + " | ".join(cell(t[s]) for s in SPLITS) + " |")
    d = result["difference_pp"]
    lines += ["", "Cue minus baseline (pooled): " + ", ".join(
        f"{SPLIT_NAMES[s]} {d[s]['pooled']:+.1f} pp" for s in SPLITS) + ".", ""]
    lines += ["## Per training seed (success rate)", "",
              "| policy | seed | in training regions | novel positions | overall | final loss |",
              "| --- | --- | --- | --- | --- | --- |"]
    for v in VARIANTS:
        for s in seeds:
            r = result["variants"][v]["per_seed"][str(s)]
            c = r["counts"]
            lines.append(f"| {LABELS[v]} | {s} | {cell(c['in_distribution'])} | {cell(c['novel'])} "
                         f"| {cell(c['overall'])} | {r['train'].get('final_loss', float('nan')):.4f} |")
    lines += ["", "| policy | split | per-seed rates | mean ± sd | min – max |",
              "| --- | --- | --- | --- | --- |"]
    for v in VARIANTS:
        for split in ("in_distribution", "novel", "novel_interior", "novel_exterior"):
            sp = result["variants"][v]["spread"][split]
            lines.append(f"| {LABELS[v]} | {SPLIT_NAMES[split]} | "
                         f"{', '.join(pct(x) for x in sp['per_seed'])} | "
                         f"{pct(sp['mean'])} ± {100 * sp['std']:.1f} pp | "
                         f"{pct(sp['min'])} – {pct(sp['max'])} |")
    lines += ["", "Per-seed difference, cue minus baseline, novel positions: " +
              ", ".join(f"seed {s} {x:+.1f} pp" for s, x in zip(seeds, d["novel"]["per_seed"])), ""]
    lines += ["## Cost", ""]
    if timings:
        lines.append("Time: " + ", ".join(f"{k.replace('_s', '')} {v:.0f} s" for k, v in timings.items())
                     + ".")
    if sps:
        lines.append(f"Training: {min(sps)}–{max(sps)} samples/s (2 torch threads; per run in "
                     "summary.json).")
    if inf:
        lines.append(f"Inference per query (server-side preprocessing + forward, 1 torch thread, "
                     f"median): {min(inf):.2f}–{max(inf):.2f} ms.")
    lines += ["", "## Files", "",
              "`heatmap_<variant>_s<seed>.png` per run, `heatmap_<variant>_pooled.png` per variant, "
              "`compare_pooled.png` and `compare_s<seed>.png` (cue minus baseline), "
              "`heatmap_oracle.png`; numbers in `summary.json`.", "", "## Figures", ""]
    for png in result["pngs"]:
        lines += [f"![{figure_caption(png)}]({png})", ""]
    (out / "summary.md").write_text("\n".join(lines))
    subprocess.run([args.binary, "page", str(out / "summary.md"), "--out", str(out / "summary.html")],
                   check=True, stdout=subprocess.DEVNULL)
    print(f"summarize: {out / 'summary.md'}, {out / 'summary.json'}, {out / 'summary.html'}, "
          f"{len(result['pngs'])} PNGs")


if __name__ == "__main__":
    sys.exit(main())
