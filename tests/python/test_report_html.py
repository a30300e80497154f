#!/usr/bin/python3
"""report.html and compare.html in a real browser: two small runs against the reference server
(the zero policy with failure videos, the oracle), their comparison, each page rendered by
headless Chromium (Debian's chromium). The screenshot must not be blank, and the page's own
script must report through the DOM (--dump-dom) that every image and video loaded, each at
the size of its file. Skips without chromium, unless AXISBENCH_REQUIRE_SYSTEM_TESTS=1."""

import json
import os
import pathlib
import re
import subprocess
import tempfile

import cv2
import numpy as np
import pytest
from conftest import BINARY, ROOT, policy_server, require  # noqa: E402

PY = "/usr/bin/python3"
CHROMIUM = "/usr/bin/chromium"
TASK = ROOT / "tasks/pick_up_bowl.json"
SWEEP = {  # 2 x 2 cells, 2 azimuths, 2 calibration levels: 16 episodes
    "name": "report_page_test",
    "grid": {"object": "bowl", "center": [0.5, 0.0], "extent": [0.4, 0.56], "nx": 2, "ny": 2},
    "azimuth_offsets_deg": [0, 30],
    "perturbations": [{}, {"rotation_deg": 3}],
    "repeats": 1, "seed": 0, "max_steps": 60, "replan_steps": 1}
EPISODES = 16
VIDEO_SIZE = "1024x256"   # front | wrist | front cue | wrist cue, 256 px each
WINDOW = (1200, 1600)     # px: the screenshot
MIN_INK_FRACTION = 0.05   # of the screenshot's pixels that are not the white page
MIN_COLOURS = 64          # distinct colours in the screenshot (text only would give few)
BUDGET_MS = 10000         # virtual time for the page to load its images and videos
BROWSER_TIMEOUT_S = 180
BAR_BGR = (74, 140, 76)   # io::HtmlBar's default colour #4c8c4a, as OpenCV reads it
BAR_TOLERANCE = 12        # per channel, for antialiasing at the bar's edges
FULL_PAGE_HEIGHT = 9000   # px: a window tall enough for a whole report page
MIN_BAR_ROW_PIXELS = 3    # bar-coloured pixels in a row that cuts through a bar
MAX_CHART_GAP = 60        # px between bars of one chart (26 px rows) versus between charts
MIN_BAR_HEIGHT = 10       # px: a bar is 16 px tall
MAX_TEMPLATE_DIFF = 0.02  # normalised squared difference: the PNG drawn as is


def chromium(*args):
    """Runs headless Chromium with a fresh profile; returns stdout."""
    with tempfile.TemporaryDirectory(prefix="axisbench-chromium-") as profile:
        proc = subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--hide-scrollbars", f"--user-data-dir={profile}",
             f"--window-size={WINDOW[0]},{WINDOW[1]}", f"--virtual-time-budget={BUDGET_MS}",
             *args], capture_output=True, text=True, timeout=BROWSER_TIMEOUT_S)
    assert proc.returncode == 0, f"chromium failed ({proc.returncode}):\n{proc.stderr[-3000:]}"
    return proc.stdout


def check_page(page, tmp, expect_videos=0, min_ink=MIN_INK_FRACTION):
    """Screenshot and DOM of `page`; returns the DOM's media sizes {src prefix: size}. A page
    of a few tables (no figures) may ask for less ink (`min_ink`)."""
    shot = tmp / f"{page.parent.name}_{page.stem}.png"
    chromium(f"--screenshot={shot}", page.as_uri())
    img = cv2.imread(str(shot))
    assert img is not None and img.shape[:2] == (WINDOW[1], WINDOW[0]), f"no screenshot of {page}"
    ink = np.any(img < 245, axis=2).mean()
    colours = len(np.unique(img.reshape(-1, 3), axis=0))
    assert ink >= min_ink, f"{page.name}: screenshot blank ({ink:.3f} of pixels inked)"
    assert colours >= MIN_COLOURS, f"{page.name}: only {colours} colours in the screenshot"

    dom = chromium("--dump-dom", page.as_uri())
    html = page.read_text()
    n_img, n_video = html.count("<img "), html.count("<video ")
    assert n_video == expect_videos
    body = re.search(r"<body([^>]*)>", dom).group(1)
    attrs = dict(re.findall(r'(data-media-\w+)="(\d+)"', body))
    assert attrs == {"data-media-total": str(n_img + n_video),
                     "data-media-loaded": str(n_img + n_video), "data-media-failed": "0"}, body
    images = re.findall(r'<img [^>]*data-loaded="([^"]+)"', dom)
    videos = re.findall(r'<video [^>]*data-loaded="([^"]+)"', dom)
    assert len(images) == n_img and len(videos) == n_video
    assert all(v == VIDEO_SIZE for v in videos), videos
    return images


def run(*cmd):
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=600,
                          env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})
    assert proc.returncode == 0, f"{cmd} failed ({proc.returncode}):\n{proc.stdout}{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    require(pathlib.Path(CHROMIUM).exists(), f"{CHROMIUM} not found: install chromium "
            "(scripts/install_deps.sh)")
    if not BINARY.exists():
        pytest.fail(f"no axisbench binary at {BINARY}: build it (scripts/build.sh)")
    tmp = tmp_path_factory.mktemp("report_html")
    sweep = tmp / "sweep.json"
    sweep.write_text(json.dumps(SWEEP))
    for name, server, extra in (("zero", ["--policy", "zero"], ["--video", "failures"]),
                                ("oracle", ["--policy", "oracle", "--target", "bowl"],
                                 ["--privileged"])):
        with policy_server(*server) as url:
            run(BINARY, "eval", "--task", TASK, "--sweep", sweep, "--policy", url,
                "--out", tmp / name, "--quiet", "--workers", 2, *extra)
    run(BINARY, "report", tmp / "zero", "--compare", tmp / "oracle", "--out", tmp / "compare")
    return tmp


def heading(html, text, level=2):
    """Whether `html` has the heading (io::HtmlPage gives each an id)."""
    return re.search(rf'<h{level}( id="[a-z0-9-]*")?>{re.escape(text)}</h{level}>', html) is not None


def png_size(path):
    h, w = cv2.imread(str(path)).shape[:2]
    return f"{w}x{h}"


def test_report_page_shows_every_heatmap_and_failure_video(runs):
    page = runs / "zero" / "report.html"
    images = check_page(page, runs, expect_videos=EPISODES)  # the zero policy fails every one
    # One image per azimuth: the heatmaps, then each azimuth's map of the stage before success
    # (pick_up_bowl: reach, then contact), each at the size of its PNG.
    assert images == [png_size(runs / "zero" / f"heatmap_{a}.png") for a in ("+0", "+30")] + [
        png_size(runs / "zero" / f"heatmap_{a}_stage_reach.png") for a in ("+0", "+30")]
    html = page.read_text()
    report = json.loads((runs / "zero" / "report.json").read_text())
    lo, hi = report["overall"]["wilson95"]
    assert f"0/{EPISODES} episodes; 95% Wilson interval [{100 * lo:.1f}%, {100 * hi:.1f}%]" in html
    for name in ("In the training regions vs novel positions", "Per camera azimuth",
                    "Per calibration perturbation level", "Heatmaps", "Failure videos",
                    "Timings and policy latency", "Where episodes are lost: stages"):
        assert heading(html, name), name
    assert html.count("<svg ") == 4  # split, azimuth, perturbation and stage bar charts
    assert "policy latency p99 (ms" in html
    assert "rotation 3 deg" in html
    # The server's metadata frame, as the server sent it.
    meta = json.loads((runs / "zero" / "policy_metadata.json").read_text())
    assert meta["policy"] == "zero" and meta["action_dim"] == 7
    assert heading(html, "Policy server metadata", 3)
    assert "<dt>server</dt><dd>axisbench scripts/serve_policy.py</dd>" in html


def full_page(page, tmp, height=FULL_PAGE_HEIGHT):
    """A screenshot of the whole of `page` (a window `height` px tall), as BGR."""
    shot = tmp / f"{page.parent.name}_{page.stem}_full.png"
    with tempfile.TemporaryDirectory(prefix="axisbench-chromium-") as profile:
        proc = subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--hide-scrollbars", f"--user-data-dir={profile}", f"--window-size={WINDOW[0]},{height}",
             f"--virtual-time-budget={BUDGET_MS}", f"--screenshot={shot}", page.as_uri()],
            capture_output=True, text=True, timeout=BROWSER_TIMEOUT_S)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return cv2.imread(str(shot))


def bar_charts(img):
    """The bar charts in a screenshot, top to bottom: runs of rows holding bar-coloured pixels
    (gaps of more than a chart's row spacing split them) with at least one bar's height of
    consecutive such rows (a banner's 1 px border in the same green is no chart)."""
    bar = np.all(np.abs(img.astype(int) - BAR_BGR) <= BAR_TOLERANCE, axis=2)
    rows = np.where(bar.sum(axis=1) >= MIN_BAR_ROW_PIXELS)[0]
    charts, start, run, tallest = [], None, 0, 0
    for i, r in enumerate(rows):
        if start is None:
            start, run, tallest = r, 0, 0
        run = run + 1 if i > 0 and rows[i - 1] == r - 1 else 1
        tallest = max(tallest, run)
        if i + 1 == len(rows) or rows[i + 1] - r > MAX_CHART_GAP:
            if tallest >= MIN_BAR_HEIGHT:
                charts.append((start, r))
            start = None
    return charts


def shown_at_natural_size(img, png):
    """Where `png` appears, pixel for pixel, in the screenshot `img` (None if nowhere)."""
    template = cv2.imread(str(png))
    score = cv2.matchTemplate(img, template, cv2.TM_SQDIFF_NORMED)
    lo, _, at, _ = cv2.minMaxLoc(score)
    return at if lo <= MAX_TEMPLATE_DIFF else None


def test_oracle_page_and_comparison_page_load_in_the_browser(runs):
    images = check_page(runs / "oracle" / "report.html", runs)
    assert len(images) == 4  # two success heatmaps, two reach heatmaps
    # The stage funnel and the stage heatmaps, by the pixels of their sections: the funnel's
    # table and bars (the oracle reaches the bowl in most episodes), then a reach heatmap.
    report = json.loads((runs / "oracle" / "report.json").read_text())
    funnel = report["overall"]["funnel"]
    assert [s["name"] for s in funnel["stages"]] == ["reach", "contact"]
    assert funnel["stages"][0]["reached"]["successes"] >= funnel["stages"][1]["reached"]["successes"]
    html = (runs / "oracle" / "report.html").read_text()
    reached = funnel["stages"][0]["reached"]
    assert f"{reached['successes']}/{reached['episodes']} = " in html
    img = full_page(runs / "oracle" / "report.html", runs)
    charts = bar_charts(img)
    # Splits, azimuths, perturbation levels, then the stages: the fourth chart holds one bar
    # per stage, drawn (a bar of zero length draws nothing: the oracle reaches the bowl).
    assert len(charts) == 4, charts
    success_map = shown_at_natural_size(img, runs / "oracle" / "heatmap_+0.png")
    reach_map = shown_at_natural_size(img, runs / "oracle" / "heatmap_+0_stage_reach.png")
    assert success_map is not None and reach_map is not None, "heatmaps not drawn"
    assert charts[3][1] < success_map[1] < reach_map[1], (charts, success_map, reach_map)
    page = runs / "compare" / "compare.html"
    images = check_page(page, runs)
    assert images == [png_size(runs / "compare" / f"compare_{a}.png") for a in ("+0", "+30")]
    html = page.read_text()
    oracle = json.loads((runs / "oracle" / "report.json").read_text())["overall"]
    k, n = oracle["successes"], oracle["episodes"]
    assert f"{k}/{n} = {100 * k / n:.1f}%" in html
    assert f"{100 * k / n:+.1f} pp" in html  # B - A overall: the oracle minus zero successes
    # The merged report of A beside it plays A's videos from A's directory.
    assert 'src="../zero/videos/episode_0.mp4"' in (runs / "compare" / "report.html").read_text()


def test_study_summary_page_shows_every_figure(tmp_path):
    require(pathlib.Path(CHROMIUM).exists(), f"{CHROMIUM} not found")
    summary = ROOT / "results/novel_position/summary.md"
    page = tmp_path / "summary.html"
    run(BINARY, "page", summary, "--out", page)
    figures = re.findall(r"^!\[[^\]]*\]\(([^)]+)\)$", summary.read_text(), re.M)
    # Every figure the study runner wrote: bars, pooled and difference heatmaps.
    assert figures == json.loads((summary.parent / "summary.json").read_text())["figures"]
    images = check_page(page, tmp_path)
    assert images == [png_size(summary.parent / f) for f in figures]
    assert heading(page.read_text(), "Cost") and heading(page.read_text(), "Figures")
