"""Reading a study's results: each run's report.json (and one pooled over seeds), the
trainers' model.json, the demo stages' facts, the server's statistics and the suite runs'
scorecards, from the runner's cache (collect) or from the summaries of a study's parts
(merged); and what is derived from them without recomputing any count (spreads over seeds,
differences from the baseline per task). No formatting: tables.py and figures.py render it."""

import hashlib
import json
import os
import pathlib
import shutil
import statistics
import subprocess

from axisbench.experiments import study as study_mod
from axisbench.paths import portable

SPLITS = study_mod.SPLITS

NEAR_ZERO_RATE = 0.05  # a baseline at or below this pooled success rate learned (almost) nothing

RATE_KEYS = ("successes", "episodes", "success_rate", "wilson95", "errors")


def tally(t):
    """A tally of report.json (k/n, rate, Wilson interval and errors, as the C++'s RateJson)
    without the fields it carries beside them (a perturbation level's "level", ...)."""
    return {k: t[k] for k in RATE_KEYS}


def breakdown(report):
    """What a summary keeps of a report.json (report.cpp's BuildReport): its counts per split,
    per azimuth (its keys, "+30", in angle order) and per perturbation level ("0", "1", ...)."""
    out = {
        "splits": {s: tally(report[s]) for s in SPLITS},
        "azimuths": {k: tally(report["per_azimuth"][k])
                     for k in sorted(report["per_azimuth"], key=float)},
        "perturbations": {str(p["level"]): tally(p) for p in report["per_perturbation"]},
    }
    # The stage funnel of each split (score::Funnel's JSON), where the episodes recorded stages.
    funnels = {s: report[s]["funnel"] for s in SPLITS if "funnel" in report[s]}
    if funnels:
        out["funnels"] = funnels
    return out


def variant_entry(label, per_seed, pooled, seeds):
    """One variant's summary in one eval: per_seed {str(seed): breakdown (plus its train and
    serve facts)}, pooled the breakdown of every seed's episodes; the spread over seeds of each
    split's rate, and of each camera azimuth's and perturbation level's."""
    entry = {"label": label, "pooled": pooled, "per_seed": per_seed,
             "spread": {sp: spread([per_seed[str(s)]["splits"][sp]["success_rate"]
                                    for s in seeds]) for sp in SPLITS}}
    for axis in ("azimuths", "perturbations"):
        entry["spread_" + axis] = {k: spread([per_seed[str(s)][axis][k]["success_rate"]
                                              for s in seeds if k in per_seed[str(s)][axis]])
                                   for k in pooled[axis]}
    return entry


def spread(rates):
    return {"per_seed": rates, "mean": statistics.fmean(rates) if rates else 0.0,
            "std": statistics.stdev(rates) if len(rates) > 1 else 0.0,
            "min": min(rates) if rates else 0.0, "max": max(rates) if rates else 0.0}


TRAIN_FACTS = ("parameters", "epochs", "train_s", "samples_per_s", "final_loss", "samples",
               "numerics", "policy", "steps", "feature_cache_s", "encoder_mode")


def train_facts(facts):
    """What the summary keeps of train_bc's facts (its model.json): no host paths."""
    return {k: facts[k] for k in TRAIN_FACTS if k in facts}


def demo_facts(facts):
    """The expert's success over a demo stage's episodes (every episode it ran, kept or not),
    from the facts file `axisbench demo --facts` wrote, as the splits are (k/n, rate, Wilson
    interval) plus "kept"; {} if there is no such file."""
    path = pathlib.Path(facts)
    if not path.exists():
        return {}
    f = json.loads(path.read_text())
    # A demo run has no error episodes: an error stops the run.
    return {**f["expert"], "errors": 0, "kept": f["kept"]}


SERVE_FACTS = ("queries", "infer_ms_p50", "infer_ms_p90")


def serve_facts(stats):
    """What the summary keeps of serve_policy --stats (a reference policy has none of these)."""
    return {k: stats[k] for k in SERVE_FACTS if k in stats and stats.get("queries")}


def run_report(run, binary):
    """The report.json of a run directory; `axisbench report RUN` writes it if the run has none
    or one from before the report held every split."""
    path = pathlib.Path(run) / "report.json"
    if not path.exists() or "novel_interior" not in json.loads(path.read_text()):
        subprocess.run([binary, "report", str(run)], check=True, stdout=subprocess.DEVNULL)
    return json.loads(path.read_text())


def pooled_report(runs, dest, label, binary):
    """The report.json of `runs` (one per seed, one sweep) pooled by `axisbench report --pool`
    into the run directory `dest` under a readable policy label: every seed's episodes, the
    pooled heatmaps."""
    if dest.exists():
        shutil.rmtree(dest)
    subprocess.run([binary, "report", *map(str, runs), "--pool", "--label", label,
                    "--out", str(dest)], check=True, stdout=subprocess.DEVNULL)
    return json.loads((dest / "report.json").read_text())


def study_header(st):
    """What summary.json says of the study itself, before any result (its files named as
    paths.portable names them)."""
    datasets = {name: {**recipe, "task": portable(study_mod.resolve(recipe["task"]))}
                for name, recipe in st["datasets"].items()}
    return {"study": st["name"], "title": st["title"], "file": portable(st["file"]),
            "quick": st["quick_mode"], "seeds": st["seeds"], "datasets": datasets,
            "variants": {v["name"]: {k: v[k] for k in ("label", "dataset", "views", "cues",
                                                         "train", "sweep", "task_name", "base")
                                     if k in v}
                         for v in st["variants"]},
            "evals": {}, "figures": []}


def collect(st, runner, out, binary):
    """The study's results collected from the runner's cache (every episode, per seed and
    pooled); the heatmaps of grid sweeps copied into `out` and named in result["figures"]. A
    pooled report is named by its place in the cache ("reports/<tag>"), as a stage is by its
    key."""
    reports = runner.cache / "reports"
    seeds = st["seeds"]
    result = study_header(st)
    result["expert"] = {}
    for name, stage in runner.datasets.items():
        rec = stage.recorded() if stage.done else {}
        result["expert"][name] = rec.get("expert") or demo_facts(stage.dir / "demo.json")

    for e in st["evals"]:
        sweep = e["sweep_json"]
        grid = sweep.get("grid")  # none: placements from the training distribution
        ev = {"label": e["label"], "sweep": sweep, "variants": {}, "references": {}}
        pooled_dirs = {}  # variant -> its pooled report, where the sweep has a grid
        for v in (v for v in st["variants"] if v["name"] in e["variants"]):
            run_dirs = [runner.runs[(e["name"], v["name"], s)].dir / "run" for s in seeds]
            per_seed = {}
            for s, d in zip(seeds, run_dirs):
                model = runner.models[(v["name"], s)]
                run = runner.runs[(e["name"], v["name"], s)]
                per_seed[str(s)] = {**breakdown(run_report(d, binary)),
                                    "train": model.recorded().get("train", {}),
                                    "serve": run.recorded().get("serve", {})}
            tag = hashlib.sha256("".join(runner.runs[(e["name"], v["name"], s)].key
                                         for s in seeds).encode()).hexdigest()[:16]
            pooled_dir = reports / tag
            pooled = pooled_report(run_dirs, pooled_dir,
                                   f"{v['label']}, {len(seeds)} seed(s) pooled", binary)
            entry = variant_entry(v["label"], per_seed, breakdown(pooled), seeds)
            ev["variants"][v["name"]] = entry
            if grid and grid.get("nx", 1) * grid.get("ny", 1) > 1:
                entry["report_dir"] = str(pooled_dir.relative_to(runner.cache))  # no host paths
                pooled_dirs[v["name"]] = pooled_dir
                for png in sorted(pooled_dir.glob("heatmap_*.png")):
                    name = f"heatmap_{e['name']}_{v['name']}_{png.stem[len('heatmap_'):]}.png"
                    shutil.copyfile(png, out / name)
                    result["figures"].append(name)
        for r in st["references"]:
            if e["name"] in r["evals"]:
                d = runner.runs[(e["name"], r["name"], None)].dir / "run"
                ev["references"][r["name"]] = {"label": r["label"],
                                               "pooled": breakdown(run_report(d, binary))}
        for a, b in st["compare"]:
            if a in pooled_dirs and b in pooled_dirs:
                dest = reports / f"{pooled_dirs[a].name}_vs_{pooled_dirs[b].name}"
                subprocess.run([binary, "report", str(pooled_dirs[a]),
                                "--compare", str(pooled_dirs[b]), "--out", str(dest)],
                               check=True, stdout=subprocess.DEVNULL)
                for png in sorted(dest.glob("compare_*.png")):
                    name = f"compare_{e['name']}_{b}_minus_{a}_{png.stem[len('compare_'):]}.png"
                    shutil.copyfile(png, out / name)
                    result["figures"].append(name)
        result["evals"][e["name"]] = ev
    if "suite" in st:
        result["suite"] = suite_results(st, runner, out, binary)
    result["stages"] = [{"kind": s.kind, "name": s.name, "key": s.key, "ran": s.ran,
                         "wall_s": s.wall_s, "commit": s.recorded().get("commit")}
                        for s in runner.stages]
    return result


SUITE_RUN_FILES = ("scorecard.json", "scorecard.html", "suite_run.json", "episodes.jsonl",
                   "policy_metadata.json")


def suite_results(st, runner, out, binary):
    """Each variant's suite run (per seed) copied into out/suite/<variant>_seed<s>/ (the run's
    provenance, its records by episode id and its scorecard), the scorecards' numbers, and a
    leaderboard of them in out/suite/."""
    suite = st["suite"]
    dest_root = out / "suite"
    if dest_root.exists():
        shutil.rmtree(dest_root)
    entries, cards = {}, []
    for (base, seed), stage in runner.suite_runs.items():
        run, dest = stage.dir / "run", dest_root / f"{base}_seed{seed}"
        dest.mkdir(parents=True)
        for name in SUITE_RUN_FILES:
            if (run / name).exists():
                shutil.copyfile(run / name, dest / name)
        card = json.loads((run / "scorecard.json").read_text())
        cards.append(str(dest / "scorecard.json"))
        entries[f"{base}_seed{seed}"] = {
            "variant": base, "seed": seed, "label": card["label"],
            "dir": os.path.relpath(dest, out), "episodes": card["episodes"],
            "ranked": card["ranked"], "not_ranked_because": card["not_ranked_because"],
            "headline": card["headline"]["rate"],
            "axes": {a: {k: card["axes"][a][k] for k in ("k", "n", "rate", "wilson95")}
                     for a in card["axes"]},
            "wall_s": stage.recorded()["wall_s"], "serve": stage.recorded().get("serve", {})}
    subprocess.run([binary, "leaderboard", *cards, "--out", str(dest_root)], check=True,
                   stdout=subprocess.DEVNULL)
    return {"file": portable(study_mod.resolve(suite["file"])), "name": suite["name"], "sha256": suite["sha256"],
            "axes": suite["axes"], "shard": suite.get("shard"), "entries": entries}


class MergeError(Exception):
    pass


def same(a, b):
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def merged(st, part_dirs):
    """(result, {figure name: the part's file}): the results of study `st` (loaded whole) joined
    from the summaries of its parts, each a run of some of its tasks (run.py --tasks), perhaps
    on other machines with other caches. The parts must come from this study file at the same
    scale, seeds and settings, and together hold every variant of every eval exactly once;
    raises MergeError naming what does not fit."""
    parts = []
    for d in map(pathlib.Path, part_dirs):
        try:
            parts.append((d, json.loads((d / "summary.json").read_text())))
        except (OSError, json.JSONDecodeError) as e:
            raise MergeError(f"{d}: no readable summary.json ({e})") from None
    result = study_header(st)
    result.update(expert={}, stages=[])
    owner = {}  # (eval, variant) -> the part holding it
    figures = {}  # name -> the part's file
    for d, r in parts:
        for k, want in (("study", st["name"]), ("quick", st["quick_mode"]), ("seeds", st["seeds"])):
            if r.get(k) != want:
                raise MergeError(f"{d}: {k} is {r.get(k)!r}, the study's is {want!r}")
        for name, spec in r["variants"].items():
            if not same(spec, result["variants"].get(name)):
                raise MergeError(f"{d}: variant {name} ran with other settings than the study "
                                 "file now gives it (rerun that part)")
        for name, recipe in r["datasets"].items():
            if not same(recipe, result["datasets"].get(name)):
                raise MergeError(f"{d}: dataset {name} was recorded from another recipe than "
                                 "the study file now gives it (rerun that part)")
        result["expert"].update(r["expert"])
        for e in st["evals"]:
            pe = r["evals"].get(e["name"])
            if pe is None:
                raise MergeError(f"{d}: no eval {e['name']}")
            if not same(pe["sweep"], e["sweep_json"]):
                raise MergeError(f"{d}: eval {e['name']} ran another sweep than the study's")
            ev = result["evals"].setdefault(e["name"], {"label": e["label"], "sweep": e["sweep_json"],
                                                        "variants": {}, "references": {}})
            for name, entry in pe["variants"].items():
                if (e["name"], name) in owner:
                    raise MergeError(f"{name} ({e['name']}) is in both {owner[e['name'], name]} "
                                     f"and {d}")
                owner[e["name"], name] = d
                ev["variants"][name] = entry
            ev["references"].update(pe["references"])
        keys = {s["key"] for s in result["stages"]}
        result["stages"] += [s for s in r["stages"] if s["key"] not in keys]
        for fig in r["figures"]:  # the heatmaps made from a part's cache travel with it
            if fig.startswith(("heatmap_", "compare_")):
                figures[fig] = d / fig
    missing = [f"{v['name']} ({e['name']})" for e in st["evals"] for v in st["variants"]
               if v["name"] in e["variants"] and (e["name"], v["name"]) not in owner]
    if missing:
        raise MergeError("no part holds " + ", ".join(missing))
    result["figures"] = list(figures)
    result["expert"] = {name: result["expert"].get(name, {}) for name in st["datasets"]}
    return result, figures


def task_results(st, e, ev, groups, expert):
    """Per task of the study: its settings, the expert's demo success, each variant's pooled
    success over every episode of the eval, the difference from the first variant (the
    baseline) in percentage points, and whether that baseline is near zero."""
    out = {}
    for t, spec, crossed in groups:
        first = next(v for v in st["variants"] if v["name"] in crossed.values())
        sweep = study_mod.deep_merge(e["sweep_json"], first["sweep"])
        variants = {b: {"variant": n, "label": ev["variants"][n]["label"],
                        "variant_label": next(v["variant_label"] for v in st["variants"]
                                              if v["name"] == n),
                        "overall": ev["variants"][n]["pooled"]["splits"]["overall"]}
                    for b, n in crossed.items() if n in ev["variants"]}
        if not variants:
            continue
        base = next(iter(variants))
        rate = {b: x["overall"]["success_rate"] for b, x in variants.items()}
        of_task = [v for v in st["variants"] if v["name"] in
                   {x["variant"] for x in variants.values()}]
        lengths = {v["train"].get("steps") for v in of_task}
        out[t] = {"label": spec["label"], "dataset": spec["dataset"], "note": spec["note"],
                  "settings": {"demos": st["datasets"][spec["dataset"]]["episodes"],
                               "policy": first["train"].get("policy", "bc"),
                               "steps": (first["train"].get("steps") if len(lengths) == 1
                                         else "per variant"),
                               "epochs": first["train"].get("epochs"),
                               "chunk": first["train"].get("chunk", 1),
                               "replan_steps": sweep.get("replan_steps"),
                               "max_steps": sweep.get("max_steps")},
                  "expert": expert.get(spec["dataset"], {}), "variants": variants,
                  "baseline": base,
                  # a comparison of cues (not of, say, training lengths): the near-zero note
                  "compares_cues": len({tuple(v["cues"]) for v in of_task}) > 1,
                  "difference_pp": {b: 100 * (rate[b] - rate[base]) for b in variants if b != base},
                  "baseline_near_zero": variants[base]["overall"]["episodes"] > 0 and
                  rate[base] <= NEAR_ZERO_RATE}
    return out


def plot_points(pl, ev):
    """[(label, [(x, counts) ...]) ...] of a plot; x in the order the study lists them."""
    return [(se["label"], [(x, ev["variants"][v]["pooled"]["splits"][pl["split"]])
                           for v, x in se["points"]]) for se in pl["series"]]


def machines(result):
    """The distinct CPU-kernel provenances (axisbench.numerics) the study's models were trained
    with, in the order first seen: one entry when every stage ran on one kind of machine."""
    seen = []
    for ev in result["evals"].values():
        for ent in ev["variants"].values():
            for r in ent["per_seed"].values():
                n = r["train"].get("numerics")
                if n and n not in seen:
                    seen.append(n)
    return seen
