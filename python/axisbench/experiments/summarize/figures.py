"""The summary's charts (matplotlib, files only): grouped bars with 95% Wilson whiskers per
eval or per task, and line plots. The heatmaps are the C++'s (`axisbench report`)."""

from axisbench.experiments.summarize.read import SPLITS, plot_points
from axisbench.experiments.summarize.tables import perturbation_name

SHORT_SPLIT_NAMES = {"in_distribution": "in regions", "novel": "novel", "novel_interior": "between",
                     "novel_exterior": "beyond", "overall": "overall"}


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
