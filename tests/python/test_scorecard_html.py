#!/usr/bin/python3
"""`axisbench suite score`, `suite compare` and `leaderboard` on hand-made suite run
directories (the files `suite run` writes), through the real binary: the JSON numbers against
counts made here, the pages in headless Chromium (the screenshot not blank, the DOM holding the
numbers), and bad input refused with exit 2, one line and nothing written. The browser part
skips without chromium, unless AXISBENCH_REQUIRE_SYSTEM_TESTS=1."""

import json
import math
import os
import pathlib
import re
import subprocess

import pytest
from conftest import BINARY, ROOT, require  # noqa: E402
from test_report_html import CHROMIUM, check_page, chromium  # the same browser checks

SHA = "5" * 64
OTHER_SHA = "6" * 64
# Episodes in the manifest per axis and task: 32 in all.
COUNTS = {"nominal": {"open_drawer": 8, "pick_up_bowl": 8}, "viewpoint": {"open_drawer": 8},
          "calibration": {"pick_up_bowl": 8}}
AXES = ["nominal", "viewpoint", "calibration"]
TOTAL = 32
HALFWIDTH = 0.10
Z = 1.959963984540054
MIN_INK_FRACTION = 0.02   # of the screenshot: the leaderboard of three rows fills little of it


def suite_run(label, sha=SHA, official=True, reasons=()):
    return {"suite": {"name": "AxisBench-v1", "sha256": sha, "file": "suites/axisbench_v1.json"},
            "label": label, "counts": COUNTS, "official": official,
            "unofficial_reasons": list(reasons),
            "policy": {"url": "ws://127.0.0.1:8000", "metadata": {"policy": label}},
            "provenance": {"harness_commit": "0123abc", "bullet": "3.24"},
            "constants": {"control_hz": 10},
            "aggregation": {"headline": "mean_of_axes", "axes": AXES,
                            "underpowered_halfwidth": HALFWIDTH}}


def make_run(path, label, succeeds, keep=lambda id_: True, **kwargs):
    """A run directory whose episode `id` succeeds when succeeds(axis, task, i)."""
    path.mkdir(parents=True)
    (path / "suite_run.json").write_text(json.dumps(suite_run(label, **kwargs)))
    lines = []
    for axis, tasks in COUNTS.items():
        for task, m in tasks.items():
            for i in range(m):
                id_ = f"{axis}/{task}/{i:04d}"
                if keep(id_):
                    lines.append(json.dumps({"id": id_, "axis": axis, "task": task,
                                             "success": succeeds(axis, task, i), "steps": 12,
                                             "error": None}))
    (path / "episodes.jsonl").write_text("\n".join(lines) + "\n")
    return path


def axisbench(*args, cwd=None):
    return subprocess.run([str(BINARY), *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=cwd, env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})


def ok(*args, **kwargs):
    proc = axisbench(*args, **kwargs)
    assert proc.returncode == 0, f"{args} failed ({proc.returncode}):\n{proc.stdout}{proc.stderr}"
    return proc


def wilson(k, n):
    p = k / n
    centre = (p + Z * Z / (2 * n)) / (1 + Z * Z / n)
    half = Z * math.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n)) / (1 + Z * Z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def cell(k, n):
    lo, hi = wilson(k, n)
    return f"{100 * k / n:.1f}% [{100 * lo:.1f}, {100 * hi:.1f}]"


# Policy A: succeeds on even-numbered nominal episodes and on viewpoint 0..2, never under
# calibration. Policy B: every nominal episode, viewpoint 0..5, calibration 0..3.
def policy_a(axis, task, i):
    return {"nominal": i % 2 == 0, "viewpoint": i < 3, "calibration": False}[axis]


def policy_b(axis, task, i):
    return {"nominal": True, "viewpoint": i < 6, "calibration": i < 4}[axis]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    if not BINARY.exists():
        pytest.fail(f"no axisbench binary at {BINARY}: build it (scripts/build.sh)")
    tmp = tmp_path_factory.mktemp("scorecard")
    make_run(tmp / "a", "policy A", policy_a)
    make_run(tmp / "b", "policy B", policy_b)
    # B's rerun lacking the last 4 calibration episodes, on another GPU driver.
    make_run(tmp / "partial", "policy B rerun", policy_b,
             keep=lambda id_: not re.match(r"calibration/pick_up_bowl/000[4-7]", id_),
             official=False, reasons=["render fingerprint differs"])
    outputs = {name: ok("suite", "score", tmp / name).stdout for name in ("a", "b", "partial")}
    ok("suite", "compare", tmp / "a", tmp / "b" / "scorecard.json", "--out", tmp / "compare")
    ok("leaderboard", tmp / "partial", tmp / "a", tmp / "b", "--out", tmp / "board")
    return tmp, outputs


def test_scorecard_numbers(runs):
    tmp, outputs = runs
    a = json.loads((tmp / "a" / "scorecard.json").read_text())
    assert a["format"] == "axisbench.scorecard/1" and a["suite"]["sha256"] == SHA
    assert a["label"] == "policy A" and a["ranked"] and a["complete"]
    assert a["episodes"] == {"done": TOTAL, "total": TOTAL}
    nominal = a["axes"]["nominal"]
    assert (nominal["k"], nominal["n"], nominal["errors"]) == (8, 16, 0)
    assert nominal["wilson95"] == pytest.approx(wilson(8, 16), abs=1e-12)
    assert a["nominal"]["k"] == 8
    assert a["axes"]["nominal"]["tasks"]["open_drawer"]["k"] == 4
    # No success under calibration: still on the card, with a note.
    calibration = a["axes"]["calibration"]
    assert (calibration["k"], calibration["n"]) == (0, 8)
    assert "no evidence" in calibration["note"]
    # Drop from nominal: 0.5 - 3/8, its Newcombe interval holds 0 and is wide.
    drop = a["axes"]["viewpoint"]["drop_from_nominal"]
    assert drop["drop"] == pytest.approx(0.5 - 3 / 8)
    lo, hi = drop["newcombe95"]
    assert lo < 0 < hi and (hi - lo) / 2 > HALFWIDTH and drop["underpowered"]
    assert a["headline"]["rate"] == pytest.approx((0.5 + 3 / 8 + 0) / 3)
    assert a["outcomes"]["nominal/open_drawer/0002"] is True
    assert a["outcomes"]["nominal/open_drawer/0003"] is False
    assert len(a["outcomes"]) == TOTAL
    assert f"{TOTAL} of {TOTAL} episodes" in outputs["a"]

    partial = json.loads((tmp / "partial" / "scorecard.json").read_text())
    assert not partial["ranked"] and not partial["complete"] and not partial["official"]
    assert partial["episodes"] == {"done": TOTAL - 4, "total": TOTAL}
    assert partial["not_ranked_because"] == [f"incomplete: {TOTAL - 4} of {TOTAL} episodes",
                                             "unofficial: render fingerprint differs"]
    assert f"{TOTAL - 4} of {TOTAL} episodes (incomplete)" in outputs["partial"]


def test_compare_numbers(runs):
    tmp, _ = runs
    c = json.loads((tmp / "compare" / "compare.json").read_text())
    assert c["paired"] == TOTAL and c["only_a"] == 0 and c["only_b"] == 0
    assert "Tango" in c["interval_method"] and "McNemar" in c["test_method"]
    # Discordant pairs: A only never; B only: 8 nominal (odd ids), 3 viewpoint, 4 calibration.
    o = c["overall"]
    assert (o["a_only"], o["b_only"]) == (0, 15)
    assert o["difference"] == pytest.approx(15 / TOTAL)
    assert o["mcnemar_p"] == pytest.approx(min(1, 2 * 1 / 2 ** 15), rel=1e-12)
    v = c["axes"]["viewpoint"]
    assert (v["n"], v["a_only"], v["b_only"]) == (8, 0, 3)
    assert v["mcnemar_p"] == pytest.approx(2 / 8)  # 2 * C(3,0) / 2^3
    lo, hi = v["tango95"]
    assert lo < 3 / 8 < hi
    md = (tmp / "compare" / "compare.md").read_text()
    # A: 8 + 3 + 0 = 11 of 32 successes, B: 16 + 6 + 4 = 26.
    assert f"| overall | {TOTAL} | 34.4 | 81.2 | +46.9 |" in md


def test_scorecard_page_in_the_browser(runs):
    tmp, _ = runs
    require(pathlib.Path(CHROMIUM).exists(), f"{CHROMIUM} not found: install chromium "
            "(scripts/install_deps.sh)")
    for name in ("a", "partial"):
        page = tmp / name / "scorecard.html"
        check_page(page, tmp, min_ink=MIN_INK_FRACTION)
        assert SHA in chromium("--dump-dom", page.as_uri())
    dom = chromium("--dump-dom", (tmp / "a" / "scorecard.html").as_uri())
    assert "Official run" in dom
    assert f"{100 * (0.5 + 3 / 8) / 3:.1f}%" in dom  # the headline
    assert "no success: no evidence about this axis" in dom
    assert cell(8, 16) in dom and cell(3, 8) in dom
    assert "<td>open_drawer</td><td>4/8</td>" in dom
    dom = chromium("--dump-dom", (tmp / "partial" / "scorecard.html").as_uri())
    assert "Unofficial run: render fingerprint differs" in dom
    assert f"Incomplete: {TOTAL - 4} of {TOTAL} episodes" in dom
    assert cell(4, 4) in dom  # the 4 calibration episodes it has, all successes


def test_leaderboard(runs):
    tmp, _ = runs
    md = (tmp / "board" / "leaderboard.md").read_text()
    rows = [line for line in md.splitlines() if line.startswith("| ") and "---" not in line][1:]
    assert [r.split(" | ")[1] for r in rows] == ["policy B", "policy A", "policy B rerun"]
    assert rows[0].startswith("| 1 | policy B | " + cell(16, 16))
    assert rows[2].startswith("| - | ") and "not ranked: incomplete" in rows[2]
    require(pathlib.Path(CHROMIUM).exists(), f"{CHROMIUM} not found")
    page = tmp / "board" / "leaderboard.html"
    check_page(page, tmp, min_ink=MIN_INK_FRACTION)
    dom = chromium("--dump-dom", page.as_uri())
    assert f"<td>{cell(8, 16)}</td>" in dom and "policy B rerun" in dom
    assert "not ranked: incomplete: 28 of 32 episodes; unofficial: render fingerprint differs" in dom


def refused(proc, *written):
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    for path in written:
        assert not path.exists(), f"{path} was written"
    return proc.stderr


def test_bad_input_exits_2_with_one_line_and_writes_nothing(runs, tmp_path):
    tmp, _ = runs
    (tmp_path / "empty").mkdir()
    err = refused(axisbench("suite", "score", tmp_path / "empty"), tmp_path / "empty" / "scorecard.json")
    assert "no suite_run.json" in err
    refused(axisbench("suite", "score", tmp_path / "missing"))
    broken = make_run(tmp_path / "broken", "x", policy_a)
    (broken / "suite_run.json").write_text("{not json")
    refused(axisbench("suite", "score", broken), broken / "scorecard.json", broken / "scorecard.html")

    other = make_run(tmp_path / "other", "other suite", policy_a, sha=OTHER_SHA)
    ok("suite", "score", other)
    err = refused(axisbench("suite", "compare", tmp / "a", other, "--out", tmp_path / "cmp"),
                  tmp_path / "cmp")
    assert SHA in err and OTHER_SHA in err
    err = refused(axisbench("leaderboard", tmp / "a", other, "--out", tmp_path / "lb"), tmp_path / "lb")
    assert "different suites" in err
    notcard = tmp_path / "report.json"
    notcard.write_text(json.dumps({"overall": {}}))
    err = refused(axisbench("leaderboard", notcard, "--out", tmp_path / "lb"), tmp_path / "lb")
    assert "not an axisbench scorecard" in err
    refused(axisbench("suite", "compare", tmp / "a", tmp_path / "nope.json", "--out", tmp_path / "cmp"),
            tmp_path / "cmp")
    # A run directory without a scorecard yet.
    err = refused(axisbench("suite", "compare", broken, tmp / "a", "--out", tmp_path / "cmp"),
                  tmp_path / "cmp")
    assert "no scorecard.json" in err


def test_compare_writes_to_the_current_directory_by_default(runs, tmp_path):
    tmp, _ = runs
    ok("suite", "compare", tmp / "a", tmp / "b", cwd=tmp_path)
    assert (tmp_path / "compare.json").exists() and (tmp_path / "compare.md").exists()


LONG_LABEL = "BC + AxisGuide (RGB + cue) (seed 0), recipe 1"


def staged(record, reached):
    """`record` with stages reach/grasp/success, the first `reached` of them reached."""
    names = ["reach", "grasp", "success"]
    record["stages"] = [{"name": n, "first_step": 3 * k if k < reached else None,
                         "at_reset": False, "at_end": k < reached} for k, n in enumerate(names)]
    record["furthest_stage"] = names[reached - 1] if reached else None
    record["furthest_stage_index"] = reached - 1
    return record


def test_leaderboard_labels_get_the_room_they_need_and_cards_show_their_funnel(runs, tmp_path):
    """A long policy name is drawn whole in the leaderboard's chart: in the screenshot its
    label's ink starts right of the chart's left edge (the bar's x minus the label column the
    markup gives). A card with stages shows its funnel section (pixels of its table)."""
    tmp, _ = runs
    long = make_run(tmp_path / "long", LONG_LABEL, policy_b)
    lines = [json.loads(l) for l in (long / "episodes.jsonl").read_text().splitlines()]
    lines = [staged(r, 3 if r["success"] else (2 if i % 2 else 1)) for i, r in enumerate(lines)]
    (long / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in lines))
    ok("suite", "score", long)
    card = json.loads((long / "scorecard.json").read_text())
    funnel = card["axes"]["nominal"]["tasks"]["open_drawer"]["funnel"]
    assert [s["name"] for s in funnel["stages"]] == ["reach", "grasp", "success"]
    assert funnel["stages"][0]["reached"]["successes"] == 8  # every episode reached something
    assert funnel["stages"][2]["reached"]["successes"] == 8  # policy B: all nominal succeed
    ok("leaderboard", long, tmp / "a", "--out", tmp_path / "board")
    require(pathlib.Path(CHROMIUM).exists(), f"{CHROMIUM} not found")
    import cv2
    import numpy as np
    from test_report_html import bar_charts, full_page
    # The card's charts, by their pixels: the axes, then one stage chart per task with stages.
    assert len(bar_charts(full_page(long / "scorecard.html", tmp_path))) == 1 + 2

    page = tmp_path / "board" / "leaderboard.html"
    html = page.read_text()
    rect = re.search(r'<rect x="(\d+)" y="\d+" width="[\d.]+" height="\d+" fill="(#[0-9a-f]{6})"', html)
    label_px, fill = int(rect.group(1)), rect.group(2)
    bgr = np.array([int(fill[5:7], 16), int(fill[3:5], 16), int(fill[1:3], 16)])
    shot = tmp_path / "board.png"
    chromium(f"--screenshot={shot}", page.as_uri())
    img = cv2.imread(str(shot)).astype(int)
    bar = np.all(np.abs(img - bgr) <= 12, axis=2)
    rows = np.where(bar.sum(axis=1) > 20)[0]
    assert rows.size, "no bar in the screenshot"
    x_bar = int(np.where(bar[rows[0]])[0].min())
    left_edge = x_bar - label_px  # the chart's left edge, in screenshot pixels (1 px = 1 CSS px)
    assert left_edge >= 0, (x_bar, label_px)
    band = img[rows.min():rows.max() + 1, :x_bar]
    ink_cols = np.where((band.max(axis=2) < 120).any(axis=0))[0]  # dark text pixels
    assert ink_cols.size, "no label text left of the bars"
    assert ink_cols.min() > left_edge + 2, (
        f"a label touches the chart's left edge (ink from x={ink_cols.min()}, edge {left_edge}): "
        "cut off")
