"""The summary of a study run by run.py: summary.json, summary.md and figures.

Every rate is a count k/n with its 95% Wilson interval, per training seed and pooled over seeds,
split by where the episode's object stood (inside the training spawn regions or at a novel
position; novel positions further into those between the regions — inside their bounding box —
and those beyond it), by camera azimuth and by calibration perturbation. Episodes that ended in
an error are left out of every rate and counted. Those counts are the C++'s, read and not
recomputed: each run's report.json and one pooled over the seeds (`axisbench report --pool`);
what is made here is what no report holds (spreads over seeds, differences between variants,
tables, charts). The scripted expert's success while recording each dataset is reported beside
them; a study with tasks gets a table and a grouped bar chart per task, and a note wherever the
first variant (the baseline) is near zero, since such a row is no evidence for or against any
variant.
"""

import hashlib
import json
import os
import pathlib
import shutil
import statistics
import subprocess

from axisbench.experiments import study as study_mod

SPLITS = study_mod.SPLITS
SPLIT_NAMES = {"in_distribution": "in training regions", "novel": "novel positions",
               "novel_interior": "novel, between the regions",
               "novel_exterior": "novel, beyond the regions", "overall": "overall"}
NEAR_ZERO_RATE = 0.05  # a baseline at or below this pooled success rate learned (almost) nothing
SHORT_SPLIT_NAMES = {"in_distribution": "in regions", "novel": "novel", "novel_interior": "between",
                     "novel_exterior": "beyond", "overall": "overall"}


RATE_KEYS = ("successes", "episodes", "success_rate", "wilson95", "errors")


def tally(t):
    """A tally of report.json (k/n, rate, Wilson interval and errors, as the C++'s RateJson)
    without the fields it carries beside them (a perturbation level's "level", ...)."""
    return {k: t[k] for k in RATE_KEYS}


def breakdown(report):
    """What a summary keeps of a report.json (report.cpp's BuildReport): its counts per split,
    per azimuth (its keys, "+30", in angle order) and per perturbation level ("0", "1", ...)."""
    return {
        "splits": {s: tally(report[s]) for s in SPLITS},
        "azimuths": {k: tally(report["per_azimuth"][k])
                     for k in sorted(report["per_azimuth"], key=float)},
        "perturbations": {str(p["level"]): tally(p) for p in report["per_perturbation"]},
    }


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


# The charts' series colours (RGB), the first (the baseline) grey.
COLOURS = ["#5a5a5a", "#286edc", "#28a03c", "#c8781e", "#963caa", "#1eaabe", "#787814"]


def pyplot():
    """matplotlib's pyplot on the Agg backend (files only, no display), imported on first use."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def rate_axis(ax):
    """A y axis of success rates in percent, 0 to 100, with a light grid."""
    ax.set_ylim(0, 1)
    ax.set_yticks([t / 100 for t in range(0, 101, 25)])
    ax.set_yticklabels([f"{t}%" for t in range(0, 101, 25)])
    ax.set_ylabel("success")
    ax.grid(axis="y", color="0.88")
    ax.set_axisbelow(True)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    ax.spines["bottom"].set_color("black")


def whisker(length):
    """A whisker's length from a rate to its interval's end: a rate of 1 can lie a rounding error
    above its Wilson interval's upper end, which matplotlib refuses as a negative length."""
    return max(0.0, length)


def bar_chart(path, title, groups, series):
    """A grouped bar chart with interval whiskers: groups = labels along x; series = list of
    (label, [(rate, lo, hi) per group]; rate None: no bar). Every legend entry in full, below
    the axes."""
    plt = pyplot()
    width = 0.8 / max(1, len(series))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.1 + 0.35 * len(series) * len(groups) + 0.4 * len(groups)),
                                    4.2))
    for s, (label, vals) in enumerate(series):
        xs = [g + (s - (len(series) - 1) / 2) * width for g, v in enumerate(vals) if v[0] is not None]
        got = [v for v in vals if v[0] is not None]
        ax.bar(xs, [v[0] for v in got], width * 0.92, label=label,
               color=COLOURS[s % len(COLOURS)],
               yerr=[[whisker(v[0] - v[1]) for v in got], [whisker(v[2] - v[0]) for v in got]],
               error_kw={"ecolor": "black", "elinewidth": 1, "capsize": 3})
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels([str(g) for g in groups])
    rate_axis(ax)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=min(3, max(1, len(series))),
              fontsize=8, frameon=False)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path.name


def plot_points(pl, ev):
    """[(label, [(x, counts) ...]) ...] of a plot; x in the order the study lists them."""
    return [(se["label"], [(x, ev["variants"][v]["pooled"]["splits"][pl["split"]])
                           for v, x in se["points"]]) for se in pl["series"]]


def line_plot(out, pl, ev):
    """Success (pooled over seeds) against the plot's x values, one line per series, 95% Wilson
    whiskers; x values equally spaced in the order given (e.g. 25, 50, 100, 200 demos)."""
    plt = pyplot()
    series = plot_points(pl, ev)
    xs = []
    for _, pts in series:
        for x, _ in pts:
            if x not in xs:
                xs.append(x)
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    for s, (label, pts) in enumerate(series):
        off = (s - (len(series) - 1) / 2) * 0.04  # whiskers side by side
        px = [xs.index(x) + off for x, _ in pts]
        r = [c["success_rate"] for _, c in pts]
        ax.errorbar(px, r, yerr=[[whisker(c["success_rate"] - c["wilson95"][0]) for _, c in pts],
                                 [whisker(c["wilson95"][1] - c["success_rate"]) for _, c in pts]],
                    marker="o", linewidth=2, capsize=3, color=COLOURS[s % len(COLOURS)], label=label)
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels([str(x) for x in xs])
    ax.set_xlim(-0.5, len(xs) - 0.5)
    ax.set_xlabel(pl["x_label"])
    rate_axis(ax)
    ax.set_title(pl["title"], fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=8, frameon=False)
    path = out / f"plot_{pl['name']}.png"
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path.name


def plot_markdown(pl, ev):
    series = plot_points(pl, ev)
    xs = [x for x, _ in series[0][1]]
    md = [f"## {pl['title']}", "", f"{SPLIT_NAMES[pl['split']]}, pooled over seeds "
          f"(x: {pl['x_label'] or 'as listed'}):", "",
          "| series | " + " | ".join(str(x) for x in xs) + " |", "| --- |" + " --- |" * len(xs)]
    for label, pts in series:
        md.append(f"| {label} | " + " | ".join(cell(c) for _, c in pts) + " |")
    return md + [""]


def pct(x):
    return f"{100 * x:.1f}%"


def cell(c):
    lo, hi = c["wilson95"]
    return f"{c['successes']}/{c['episodes']} = {pct(c['success_rate'])} [{pct(lo)}, {pct(hi)}]"


def fresh_out(out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for old in list(out.glob("*.png")) + [out / n for n in ("summary.md", "summary.json",
                                                           "summary.html", "stages.json")]:
        old.unlink(missing_ok=True)
    return out


def study_header(st):
    """What summary.json says of the study itself, before any result."""
    return {"study": st["name"], "title": st["title"], "file": st["file"],
            "quick": st["quick_mode"], "seeds": st["seeds"], "datasets": st["datasets"],
            "variants": {v["name"]: {k: v[k] for k in ("label", "dataset", "views", "cues",
                                                         "train", "sweep", "task_name", "base")
                                     if k in v}
                         for v in st["variants"]},
            "evals": {}, "figures": []}


def write(st, runner, out, binary):
    """Collects the study's results from the runner's cache (every episode, per seed and
    pooled; the heatmaps of grid sweeps) and renders them (render())."""
    out = fresh_out(out)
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
                entry["report_dir"] = os.path.relpath(pooled_dir, study_mod.ROOT)  # no host paths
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
            if a in ev["variants"] and b in ev["variants"] and "report_dir" in ev["variants"][a]:
                dest = reports / (pathlib.Path(ev["variants"][a]["report_dir"]).name + "_vs_" +
                                  pathlib.Path(ev["variants"][b]["report_dir"]).name)
                subprocess.run([binary, "report", str(study_mod.resolve(ev["variants"][a]["report_dir"])),
                                "--compare", str(study_mod.resolve(ev["variants"][b]["report_dir"])),
                                "--out", str(dest)],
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
    render(st, result, out, binary)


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
    return {"file": suite["file"], "name": suite["name"], "sha256": suite["sha256"],
            "axes": suite["axes"], "shard": suite.get("shard"), "entries": entries}


def suite_markdown(res):
    md = [f"## {res['name']}: one scorecard per variant and seed", "",
          f"Suite `{res['file']}` (sha256 `{res['sha256']}`), axes {', '.join(res['axes'])}"
          + (f", shard {res['shard']}" if res["shard"] else "") + ": each variant's per-task "
          "checkpoints behind one server, routed by the prompt (serve_policy.py --route). "
          "Scorecards and records in `suite/`, ranked in `suite/leaderboard.md`.", "",
          "| policy | " + " | ".join(res["axes"]) + " | headline | episodes | suite run |",
          "| --- | " + " | ".join("---" for _ in res["axes"]) + " | --- | --- | --- |"]
    for e in res["entries"].values():
        cells = [cell({"successes": a["k"], "episodes": a["n"], "success_rate": a["rate"],
                       "wilson95": a["wilson95"]}) for a in (e["axes"][x] for x in res["axes"])]
        headline = pct(e["headline"]) if e["headline"] is not None else \
            "none (" + "; ".join(e["not_ranked_because"]) + ")"
        md.append(f"| {e['label']} | " + " | ".join(cells) + f" | {headline} | "
                  f"{e['episodes']['done']}/{e['episodes']['total']} | "
                  f"{e['wall_s'] / 60:.1f} min |")
    return md + [""]


def render(st, result, out, binary):
    """summary.md, summary.json, stages.json, summary.html and the charts, from `result`: the
    study's results as write() collected them from the cache, or as merge() joined them from
    the summaries of the study's parts. `result["figures"]` names the figures already in `out`
    (heatmaps); the charts made here are added to it."""
    seeds = st["seeds"]
    md = [f"# {st['title']}", ""]
    if st["question"]:
        md += [st["question"], ""]
    md += [f"Study file `{pathlib.Path(st['file']).name}`"
           f"{' run with --quick (tiny scale: these numbers mean nothing)' if st['quick_mode'] else ''}; "
           f"training seeds {', '.join(map(str, seeds))}. Brackets: 95% Wilson intervals. "
           "Rates leave out episodes that ended in an error (counted in summary.json).", ""]
    md += ["Expert demonstrations (the scripted expert's success over every episode the demo "
           "stage ran, from the training distribution; only successes are kept): " + "; ".join(
               f"{name} {cell(c)}" if c else f"{name} (not recorded)"
               for name, c in result["expert"].items()) + ".", ""]
    groups = study_mod.task_groups(st)
    for e in st["evals"]:
        ev = result["evals"][e["name"]]
        names = [v for v in st["variants"] if v["name"] in e["variants"]]
        if groups:  # with tasks, the per-task chart is this eval's figure
            ev["tasks"] = task_results(st, e, ev, groups, result["expert"])
            md += task_markdown(e, ev, st)
            result["figures"].append(task_figure(out, e, ev, st))
        md += eval_markdown(e, ev, names, seeds, st)
        if not groups:
            result["figures"].append(eval_figure(out, e, ev, names))

    for pl in st["plots"]:
        result["figures"].append(line_plot(out, pl, result["evals"][pl["eval"]]))
        md += plot_markdown(pl, result["evals"][pl["eval"]])
    if "suite" in result:
        md += suite_markdown(result["suite"])

    result["commits"] = sorted({s["commit"] or "unrecorded" for s in result["stages"]})
    result["machines"] = machines(result)
    wall = {}
    for s in result["stages"]:
        wall[s["kind"]] = wall.get(s["kind"], 0.0) + (s["wall_s"] or 0.0)
    result["wall_s"] = wall
    md += cost_markdown(result, st)
    md += ["", "## Figures", ""] if result["figures"] else []
    for fig in result["figures"]:
        md += [f"![{figure_caption(fig, st)}]({fig})", ""]
    (out / "summary.json").write_text(json.dumps(result, indent=1) + "\n")
    (out / "stages.json").write_text(json.dumps(result["stages"], indent=1) + "\n")
    (out / "summary.md").write_text("\n".join(md))
    subprocess.run([binary, "page", str(out / "summary.md"), "--out", str(out / "summary.html")],
                   check=True, stdout=subprocess.DEVNULL)


class MergeError(Exception):
    pass


def same(a, b):
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def merge(st, part_dirs, out, binary):
    """One summary of study `st` (loaded whole) from the summaries of its parts, each a run of
    some of its tasks (run.py --tasks), perhaps on other machines with other caches: their
    results side by side, rendered as one run of the whole study renders them. The parts must
    come from this study file at the same scale, seeds and settings, and together hold every
    variant of every eval exactly once; raises MergeError naming what does not fit."""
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
    if any(pathlib.Path(out).resolve() == d.resolve() for d, _ in parts):
        raise MergeError(f"{out}: the merged summary would overwrite a part")
    out = fresh_out(out)
    for fig, src in figures.items():
        shutil.copyfile(src, out / fig)
    result["figures"] = list(figures)
    result["expert"] = {name: result["expert"].get(name, {}) for name in st["datasets"]}
    render(st, result, out, binary)


def figure_caption(fig, st):
    """A caption for one of the figures write() makes (their names say what they show)."""
    labels = {v["name"]: v["label"] for v in st["variants"]}
    evals = {e["name"]: e["label"] for e in st["evals"]}
    stem = fig[:-len(".png")]
    kind, rest = stem.split("_", 1)
    if kind == "plot":
        return next(p["title"] for p in st["plots"] if p["name"] == rest)
    if kind == "bars":
        return f"{evals.get(rest, rest)}: success per variant with 95% Wilson intervals"
    if kind == "tasks":
        return (f"{evals.get(rest, rest)}: success per task and variant, pooled over seeds, with "
                "95% Wilson intervals; the expert's success over the demonstrations last")
    ev = next(n for n in sorted(evals, key=len, reverse=True) if rest.startswith(n + "_"))
    rest = rest[len(ev) + 1:]
    rest, azimuth = rest.rsplit("_", 1)
    if kind == "compare":
        b, a = rest.split("_minus_")
        return f"{evals[ev]}, azimuth {azimuth}°: {labels[b]} minus {labels[a]}, pooled over seeds"
    return f"{evals[ev]}, azimuth {azimuth}°: success per cell, {labels[rest]}, pooled over seeds"


def eval_markdown(e, ev, names, seeds, st):
    md = [f"## {e['label']}", ""]
    splits = [s for s in SPLITS if any(ev["variants"][v["name"]]["pooled"]["splits"][s]["episodes"]
                                       for v in names)]
    md += ["Pooled over seeds:", "", "| policy | " + " | ".join(SPLIT_NAMES[s] for s in splits) + " |",
           "| --- |" + " --- |" * len(splits)]
    rows = [(ev["variants"][v["name"]]["label"], ev["variants"][v["name"]]["pooled"]) for v in names]
    rows += [(r["label"] + " (reference)", r["pooled"]) for r in ev["references"].values()]
    for label, b in rows:
        md.append(f"| {label} | " + " | ".join(cell(b["splits"][s]) for s in splits) + " |")
    base = ev["variants"][names[0]["name"]]
    if len(names) > 1:
        md += ["", f"Difference from {base['label']} (pooled, percentage points): " + "; ".join(
            f"{ev['variants'][v['name']]['label']}: " + ", ".join(
                f"{SPLIT_NAMES[s]} {100 * (ev['variants'][v['name']]['pooled']['splits'][s]['success_rate'] - base['pooled']['splits'][s]['success_rate']):+.1f}"
                for s in splits) for v in names[1:]) + "."]
    md += ["", "Per training seed (success rate; mean ± sd over seeds):", "",
           "| policy | " + " | ".join(SPLIT_NAMES[s] for s in splits) + " |",
           "| --- |" + " --- |" * len(splits)]
    for v in names:
        ent = ev["variants"][v["name"]]
        md.append(f"| {ent['label']} | " + " | ".join(
            ", ".join(pct(x) for x in ent["spread"][s]["per_seed"]) +
            f" ({pct(ent['spread'][s]['mean'])} ± {100 * ent['spread'][s]['std']:.1f})"
            for s in splits) + " |")
    for axis, title, fmt in (("azimuths", "camera azimuth offset", "{}°"),
                             ("perturbations", "perturbation level", "{}")):
        keys = list(base["pooled"][axis])
        if len(keys) < 2:
            continue
        header = [fmt.format(k) for k in keys]
        if axis == "perturbations":
            header = [perturbation_name(e, k) for k in keys]
        md += ["", f"Per {title} (pooled over seeds):", "",
               "| policy | " + " | ".join(header) + " | average |",
               "| --- |" + " --- |" * (len(keys) + 1)]
        for label, b in rows:
            rates = [b[axis][k]["success_rate"] for k in keys]
            md.append(f"| {label} | " + " | ".join(cell(b[axis][k]) for k in keys) +
                      f" | {pct(statistics.fmean(rates))} |")
        md += ["", "Average: the mean of the columns' rates (each column the same number of "
               "episodes unless some ended in an error)."]
        if len(names) > 1:
            md += ["", f"Difference from {base['label']} per {title} (pooled, percentage points):",
                   "", "| policy | " + " | ".join(header) + " | average |",
                   "| --- |" + " --- |" * (len(keys) + 1)]
            for v in names[1:]:
                b = ev["variants"][v["name"]]["pooled"]
                diffs = [100 * (b[axis][k]["success_rate"] - base["pooled"][axis][k]["success_rate"])
                         for k in keys]
                md.append(f"| {ev['variants'][v['name']]['label']} | " +
                          " | ".join(f"{d:+.1f}" for d in diffs) +
                          f" | {statistics.fmean(diffs):+.1f} |")
        if len(seeds) > 1:
            md += ["", f"Per {title}, per training seed (success rate; mean ± sd over seeds):", "",
                   "| policy | " + " | ".join(header) + " |", "| --- |" + " --- |" * len(keys)]
            for v in names:
                sp = ev["variants"][v["name"]]["spread_" + axis]
                md.append(f"| {ev['variants'][v['name']]['label']} | " + " | ".join(
                    ", ".join(pct(x) for x in sp[k]["per_seed"]) +
                    f" ({pct(sp[k]['mean'])} ± {100 * sp[k]['std']:.1f})" for k in keys) + " |")
    md.append("")
    return md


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
        out[t] = {"label": spec["label"], "dataset": spec["dataset"], "note": spec["note"],
                  "settings": {"demos": st["datasets"][spec["dataset"]]["episodes"],
                               "policy": first["train"].get("policy", "bc"),
                               "steps": first["train"].get("steps"),
                               "epochs": first["train"].get("epochs"),
                               "chunk": first["train"].get("chunk", 1),
                               "replan_steps": sweep.get("replan_steps"),
                               "max_steps": sweep.get("max_steps")},
                  "expert": expert.get(spec["dataset"], {}), "variants": variants,
                  "baseline": base,
                  "difference_pp": {b: 100 * (rate[b] - rate[base]) for b in variants if b != base},
                  "baseline_near_zero": variants[base]["overall"]["episodes"] > 0 and
                  rate[base] <= NEAR_ZERO_RATE}
    return out


def settings_text(x):
    steps = "the task's" if x["max_steps"] in (None, -1) else str(x["max_steps"])
    if x.get("policy") == "dp":  # replan 0: the policy's own chunk (DP's n_action_steps)
        replan = "the policy's chunk" if not x["replan_steps"] else x["replan_steps"]
        return (f"{x['demos']} demos, Diffusion Policy, {x['steps']} gradient steps, "
                f"replan {replan}, {steps} max steps")
    return (f"{x['demos']} demos, {x['epochs'] if x['epochs'] is not None else 'default'} epochs, "
            f"chunk {x['chunk']}, replan {x['replan_steps']}, {steps} max steps")


def task_markdown(e, ev, st):
    tasks = ev["tasks"]
    bases = list(dict.fromkeys(b for t in tasks.values() for b in t["variants"]))
    labels = {b: next(t["variants"][b]["variant_label"] for t in tasks.values() if b in t["variants"])
              for b in bases}
    md = [f"## {e['label']}: per task", "",
          f"Every episode of the eval, pooled over training seeds {', '.join(map(str, st['seeds']))}; "
          "the expert column is the scripted expert's success over the task's demonstration "
          "episodes (the same training distribution and success predicate).", "",
          "| task | settings | expert (demonstrations) | " + " | ".join(labels[b] for b in bases) + " |",
          "| --- | --- | --- |" + " --- |" * len(bases)]
    for t in tasks.values():
        md.append(f"| {t['label']} | {settings_text(t['settings'])} | "
                  f"{cell(t['expert']) if t['expert'] else 'n/a'} | " +
                  " | ".join(cell(t["variants"][b]["overall"]) if b in t["variants"] else "–"
                             for b in bases) + " |")
    if len(bases) > 1:
        md += ["", f"Difference from {labels[bases[0]]} (pooled, percentage points): " + "; ".join(
            f"{t['label']}: " + ", ".join(f"{labels[b]} {d:+.1f}" for b, d in t["difference_pp"].items())
            for t in tasks.values()) + "."]
    near = [t for t in tasks.values() if t["baseline_near_zero"]]
    if near:
        md += [""]
        for t in near:
            b = t["variants"][t["baseline"]]
            md.append(f"- **{t['label']}: no evidence for or against the cue.** {b['variant_label']} "
                      f"succeeds in {cell(b['overall'])}, at or below {pct(NEAR_ZERO_RATE)}: at these "
                      "settings the policy has not learned the task, so a difference on this row "
                      "says nothing about what the cue does for a policy that can do it. The expert "
                      f"succeeded in {cell(t['expert']) if t['expert'] else 'n/a (not recorded)'} of "
                      "its demonstrations.")
    notes = [t for t in tasks.values() if t["note"]]
    if notes:
        md += ["", "Settings per task, the same for every variant of the task:", ""]
        md += [f"- {t['label']} ({settings_text(t['settings'])}): {t['note']}" for t in notes]
    return md + [""]


def task_figure(out, e, ev, st):
    """Grouped bars: one group per task, one bar per variant (pooled, 95% Wilson whiskers), the
    expert's demonstration success last."""
    tasks = list(ev["tasks"].values())
    bases = list(dict.fromkeys(b for t in tasks for b in t["variants"]))
    series = []
    for b in bases:
        label = next(t["variants"][b]["variant_label"] for t in tasks if b in t["variants"])
        series.append((label, [(t["variants"][b]["overall"]["success_rate"],
                                *t["variants"][b]["overall"]["wilson95"])
                               if b in t["variants"] else (None, 0, 0) for t in tasks]))
    series.append(("expert (demos)", [(t["expert"]["success_rate"], *t["expert"]["wilson95"])
                                      if t["expert"] else (None, 0, 0) for t in tasks]))
    return bar_chart(out / f"tasks_{e['name']}.png",
                     f"{e['name']}: success per task, 95% Wilson interval",
                     [t["label"] for t in tasks], series)


PERTURBATION_UNITS = {"rotation_deg": "°", "translation_cm": " cm", "focal_pct": " % f",
                      "principal_px": " px c"}


def perturbation_name(e, level, short=False):
    """The sweep's perturbation `level` by its non-zero fields: "rotation_deg 3,
    translation_cm 1" (tables), "3°, 1 cm" (short, figure labels); "none" if all are zero."""
    p = e["sweep_json"]["perturbations"][int(level)]
    if short:
        return ", ".join(f"{v:g}{PERTURBATION_UNITS.get(k, ' ' + k)}"
                         for k, v in p.items() if v) or "none"
    return ", ".join(f"{k} {v:g}" for k, v in p.items() if v) or "none"


def eval_figure(out, e, ev, names):
    base = ev["variants"][names[0]["name"]]["pooled"]
    if len(base["azimuths"]) > 1:
        axis, groups = "azimuths", list(base["azimuths"])
        labels = [f"{g} deg" for g in groups]
    elif len(base["perturbations"]) > 1:
        axis, groups = "perturbations", list(base["perturbations"])
        labels = [perturbation_name(e, g, short=True) for g in groups]
    else:
        axis = "splits"
        groups = [s for s in SPLITS if base["splits"][s]["episodes"]]
        labels = [SHORT_SPLIT_NAMES[g] for g in groups]
    series = []
    for v in names:
        b = ev["variants"][v["name"]]["pooled"][axis]
        series.append((ev["variants"][v["name"]]["label"],
                       [(b[g]["success_rate"], *b[g]["wilson95"]) if g in b else (None, 0, 0)
                        for g in groups]))
    return bar_chart(out / f"bars_{e['name']}.png", f"{e['name']}: success rate, 95% Wilson interval",
                     labels, series)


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


def cost_markdown(result, st):
    md = ["## Cost", ""]
    md.append("Wall time of the stages (as first run, cached ones included): " + ", ".join(
        f"{k} {v / 60:.1f} min" for k, v in result["wall_s"].items()) + ".")
    md.append("Stages run at commit " + ", ".join(f"`{c}`" for c in result["commits"]) + ".")
    sps, inf = {}, {}
    for ev in result["evals"].values():
        for name, ent in ev["variants"].items():
            for r in ent["per_seed"].values():
                if r["train"].get("samples_per_s"):
                    sps.setdefault(name, set()).add(r["train"]["samples_per_s"])
                if r["serve"].get("infer_ms_p50"):
                    inf.setdefault(name, []).append(r["serve"]["infer_ms_p50"])
    if sps:
        md.append("Training samples/s: " + "; ".join(
            f"{n} {min(v):.0f}–{max(v):.0f}" for n, v in sps.items()) + ".")
    for m in result["machines"]:
        md.append(f"Trained on {m.get('cpu_model', '?')} with torch {m.get('torch', '?')}, "
                  f"{m.get('torch_threads', '?')} thread(s), CPU kernels {m.get('kernel_isa', '?')} "
                  "(axisbench.numerics: the same weights on any x86-64 CPU with AVX2).")
    if inf:
        md.append("Server inference per query (preprocessing + forward, median): " + "; ".join(
            f"{n} {min(v):.2f}–{max(v):.2f} ms" for n, v in inf.items()) + ".")
    for e in result.get("suite", {}).get("entries", {}).values():
        ms = [r["infer_ms_p50"] for r in e["serve"].values() if r.get("infer_ms_p50")]
        md.append(f"Suite run of {e['label']}: {e['wall_s'] / 60:.1f} min"
                  + (f", server inference per query (median by task) {min(ms):.2f}–{max(ms):.2f} ms"
                     if ms else "") + ".")
    if result["figures"]:
        md += ["", "Figures: `bars_<eval>.png` (success with intervals), "
               "`heatmap_<eval>_<variant>_<azimuth>.png` (pooled over seeds), "
               "`compare_<eval>_<b>_minus_<a>_<azimuth>.png`; every number in `summary.json`."]
    return md
