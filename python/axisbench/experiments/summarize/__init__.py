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

read.py reads the results (from the runner's cache, or the summaries of a study's parts),
tables.py writes the markdown, figures.py draws the charts; write(), merge() and render() here
put them together.
"""

import json
import pathlib
import shutil
import subprocess

from axisbench.experiments import study as study_mod
from axisbench.experiments.summarize import figures, read, tables
from axisbench.experiments.summarize.read import MergeError  # noqa: F401 (run.py's)


def fresh_out(out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for old in list(out.glob("*.png")) + [out / n for n in ("summary.md", "summary.json",
                                                           "summary.html", "stages.json")]:
        old.unlink(missing_ok=True)
    return out


def write(st, runner, out, binary):
    """Collects the study's results from the runner's cache (every episode, per seed and
    pooled; the heatmaps of grid sweeps) and renders them (render())."""
    out = fresh_out(out)
    render(st, read.collect(st, runner, out, binary), out, binary)


def merge(st, part_dirs, out, binary):
    """One summary of study `st` (loaded whole) from the summaries of its parts (read.merged),
    rendered as one run of the whole study renders them; raises MergeError naming what does
    not fit."""
    result, part_figures = read.merged(st, part_dirs)
    if any(pathlib.Path(out).resolve() == pathlib.Path(d).resolve() for d in part_dirs):
        raise MergeError(f"{out}: the merged summary would overwrite a part")
    out = fresh_out(out)
    for fig, src in part_figures.items():
        shutil.copyfile(src, out / fig)
    render(st, result, out, binary)


def render(st, result, out, binary):
    """summary.md, summary.json, stages.json, summary.html and the charts, from `result`: the
    study's results as write() collected them from the cache, or as merge() joined them from
    the summaries of the study's parts. `result["figures"]` names the figures already in `out`
    (heatmaps); the charts made here are added to it."""
    seeds = st["seeds"]
    md = tables.header_markdown(st, result)
    groups = study_mod.task_groups(st)
    for e in st["evals"]:
        ev = result["evals"][e["name"]]
        names = [v for v in st["variants"] if v["name"] in e["variants"]]
        if groups:  # with tasks, the per-task chart is this eval's figure
            ev["tasks"] = read.task_results(st, e, ev, groups, result["expert"])
            md += tables.task_markdown(e, ev, st)
            result["figures"].append(figures.task_figure(out, e, ev, st))
        md += tables.eval_markdown(e, ev, names, seeds, st)
        if not groups:
            result["figures"].append(figures.eval_figure(out, e, ev, names))

    for pl in st["plots"]:
        result["figures"].append(figures.line_plot(out, pl, result["evals"][pl["eval"]]))
        md += tables.plot_markdown(pl, result["evals"][pl["eval"]])
    if "suite" in result:
        md += tables.suite_markdown(result["suite"])

    result["commits"] = sorted({s["commit"] or "unrecorded" for s in result["stages"]})
    result["machines"] = read.machines(result)
    wall = {}
    for s in result["stages"]:
        wall[s["kind"]] = wall.get(s["kind"], 0.0) + (s["wall_s"] or 0.0)
    result["wall_s"] = wall
    md += tables.cost_markdown(result, st)
    md += ["", "## Figures", ""] if result["figures"] else []
    for fig in result["figures"]:
        md += [f"![{tables.figure_caption(fig, st)}]({fig})", ""]
    (out / "summary.json").write_text(json.dumps(result, indent=1) + "\n")
    (out / "stages.json").write_text(json.dumps(result["stages"], indent=1) + "\n")
    (out / "summary.md").write_text("\n".join(md))
    subprocess.run([binary, "page", str(out / "summary.md"), "--out", str(out / "summary.html")],
                   check=True, stdout=subprocess.DEVNULL)
