"""The summary's markdown (summary.md; `axisbench page` makes summary.html from it): the
tables of every eval, task, plot and suite run, the cost and the figures' captions."""

import pathlib
import statistics

from axisbench.experiments.summarize.read import NEAR_ZERO_RATE, SPLITS, plot_points

SPLIT_NAMES = {"in_distribution": "in training regions", "novel": "novel positions",
               "novel_interior": "novel, between the regions",
               "novel_exterior": "novel, beyond the regions", "overall": "overall"}


def pct(x):
    return f"{100 * x:.1f}%"


def cell(c):
    lo, hi = c["wilson95"]
    return f"{c['successes']}/{c['episodes']} = {pct(c['success_rate'])} [{pct(lo)}, {pct(hi)}]"


def header_markdown(st, result):
    """The summary's title, question, what its numbers are and the expert's success."""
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
    return md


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
    md += stage_markdown(rows, splits)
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


def stage_markdown(rows, splits):
    """Where each policy lost its episodes: per policy and split, each stage's episodes reached
    (pooled over seeds) and, in brackets, the rate given the stage before. Empty for results
    recorded before stages existed."""
    funnels = [(label, b["funnels"]) for label, b in rows if "funnels" in b]
    if not funnels:
        return []
    md = ["", "Task stages (pooled over seeds; each stage's episodes reached, in brackets the rate "
          "given the stage before; the last stage is the task's success):"]
    names = None
    for label, f in funnels:
        # A table per run of policies with the same stages (a task study: one per task).
        own = [st["name"] for st in next(iter(f.values()))["stages"]]
        if own != names:
            names = own
            md += ["", "| policy | positions | " + " | ".join(names) + " | mean progress |",
                   "| --- | --- |" + " --- |" * (len(names) + 1)]
        for s in splits:
            if s not in f or f[s]["episodes"] == 0:
                continue
            cells = []
            for k, st in enumerate(f[s]["stages"]):
                r, g = st["reached"], st["given_previous"]
                text = f"{r['successes']}/{r['episodes']} ({pct(r['success_rate'])})"
                if k > 0 and g["episodes"]:
                    text += f" [{pct(g['success_rate'])}]"
                cells.append(text)
            md.append(f"| {label} | {SPLIT_NAMES[s]} | " + " | ".join(cells) +
                      f" | {pct(f[s]['mean_progress'])} |")
    return md


def settings_text(x):
    steps = "the task's" if x["max_steps"] in (None, -1) else str(x["max_steps"])
    if x.get("policy") == "dp":  # replan 0: the policy's own chunk (DP's n_action_steps)
        replan = "the policy's chunk" if not x["replan_steps"] else x["replan_steps"]
        return (f"{x['demos']} demos, Diffusion Policy, {x['steps']} gradient steps, "
                f"replan {replan}, {steps} max steps")
    if x.get("steps") == "per variant":
        length = "gradient steps per variant"
    elif x.get("steps") is not None:
        length = f"{x['steps']} gradient steps"
    else:
        length = f"{x['epochs'] if x['epochs'] is not None else 'default'} epochs"
    return (f"{x['demos']} demos, {length}, chunk {x['chunk']}, replan {x['replan_steps']}, "
            f"{steps} max steps")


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
    near = [t for t in tasks.values() if t["baseline_near_zero"] and t.get("compares_cues", True)]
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


def plot_markdown(pl, ev):
    series = plot_points(pl, ev)
    xs = [x for x, _ in series[0][1]]
    md = [f"## {pl['title']}", "", f"{SPLIT_NAMES[pl['split']]}, pooled over seeds "
          f"(x: {pl['x_label'] or 'as listed'}):", "",
          "| series | " + " | ".join(str(x) for x in xs) + " |", "| --- |" + " --- |" * len(xs)]
    for label, pts in series:
        md.append(f"| {label} | " + " | ".join(cell(c) for _, c in pts) + " |")
    return md + [""]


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
        staged = any("_stage_" in f for f in result["figures"])
        md += ["", "Figures: `bars_<eval>.png` (success with intervals), "
               "`heatmap_<eval>_<variant>_<azimuth>.png` (pooled over seeds), "
               + ("`heatmap_<eval>_<variant>_<azimuth>_stage_<stage>.png` (episodes reaching each "
                  "stage before the last), " if staged else "") +
               "`compare_<eval>_<b>_minus_<a>_<azimuth>.png`; every number in `summary.json`."]
    return md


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
    stage = None
    if "_stage_" in rest:  # a stage heatmap: <variant>_<azimuth>_stage_<stage>
        rest, stage = rest.split("_stage_", 1)
    rest, azimuth = rest.rsplit("_", 1)
    if stage is not None:
        return (f"{evals[ev]}, azimuth {azimuth}°: episodes reaching the stage {stage} per cell, "
                f"{labels[rest]}, pooled over seeds")
    if kind == "compare":
        b, a = rest.split("_minus_")
        return f"{evals[ev]}, azimuth {azimuth}°: {labels[b]} minus {labels[a]}, pooled over seeds"
    return f"{evals[ev]}, azimuth {azimuth}°: success per cell, {labels[rest]}, pooled over seeds"
