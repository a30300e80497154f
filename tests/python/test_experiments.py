"""scripts/experiments/run.py: every study file under experiments/ runs end to end with --quick
(real demos, training, a served checkpoint, evaluation, summary), and the stage cache redoes
only what changed. Run with /usr/bin/python3 -m pytest (needs python3-torch and the binary);
AXISBENCH_STUDIES=stem[,stem...] runs only those study files (the tests of others skip)."""

import json
import os
import pathlib
import shutil
import subprocess
import sys

import statistics

import numpy as np
import pytest

pytest.importorskip("torch", reason="python3-torch is not installed")

from conftest import BINARY, ROOT, json_strings  # noqa: E402
RUN = ROOT / "scripts" / "experiments" / "run.py"
ALL_STUDIES = sorted((ROOT / "experiments").glob("*.json"))
ONLY = [x for x in os.environ.get("AXISBENCH_STUDIES", "").split(",") if x]
STUDIES = [s for s in ALL_STUDIES if not ONLY or s.stem in ONLY]
TASK_STUDIES = [s for s in STUDIES if "tasks" in json.loads(s.read_text())]
RUN_TIMEOUT_S = 900
WILSON_SLACK = 1e-12  # a rate lies inside its own interval, up to rounding
from axisbench.experiments.summarize import figures, read, tables  # noqa: E402


def run(study, out, cache, *extra, check=True):
    proc = subprocess.run(["/usr/bin/python3", str(RUN), str(study), "--quick", "--out", str(out),
                           "--cache", str(cache), "--binary", BINARY, *map(str, extra)],
                          capture_output=True, text=True, timeout=RUN_TIMEOUT_S,
                          env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})
    if check:
        assert proc.returncode == 0, f"{study.name}:\n{proc.stdout}\n{proc.stderr}"
    return proc


def run_at_its_settings(study, out, cache):
    """The study file run without --quick (a test's own tiny file), into out and cache."""
    return subprocess.run(["/usr/bin/python3", str(RUN), str(study), "--out", str(out),
                           "--cache", str(cache), "--binary", BINARY],
                          capture_output=True, text=True, timeout=RUN_TIMEOUT_S,
                          env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})


def dry_run(study):
    """run.py --dry-run of the study file: what it would run, or its refusal (exit 2)."""
    return subprocess.run(["/usr/bin/python3", str(RUN), str(study), "--dry-run", "--binary",
                           BINARY], capture_output=True, text=True, timeout=60,
                          env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})


def ran(out):
    return sorted(s["name"] for s in json.loads((out / "stages.json").read_text()) if s["ran"])


@pytest.fixture(scope="module")
def quick_runs(tmp_path_factory):
    """Each study run once with --quick: {study stem: (out, cache, stdout)}."""
    if not pathlib.Path(BINARY).exists():
        pytest.fail(f"no axisbench binary at {BINARY}: build it (scripts/build.sh)")
    results = {}
    for study in STUDIES:
        tmp = tmp_path_factory.mktemp(study.stem)
        proc = run(study, tmp / "out", tmp / "cache")
        results[study.stem] = (tmp / "out", tmp / "cache", proc.stdout)
    return results


def test_there_are_studies():
    assert any(s.stem == "novel_position" for s in ALL_STUDIES)


def quick_run_of(quick_runs, stem):
    if stem not in quick_runs:
        pytest.skip(f"{stem} is not in AXISBENCH_STUDIES")
    return quick_runs[stem]


@pytest.mark.parametrize("study", STUDIES, ids=[s.stem for s in STUDIES])
def test_study_runs_quick_and_summarises_every_variant(study, quick_runs):
    out, _, stdout = quick_runs[study.stem]
    spec = json.loads(study.read_text())
    summary = json.loads((out / "summary.json").read_text())
    assert summary["quick"] is True
    assert summary["seeds"] == spec["quick"].get("seeds", spec["seeds"])
    md = (out / "summary.md").read_text()
    for e in spec.get("evals", []):
        ev = summary["evals"][e["name"]]
        wanted = e.get("variants", [v["name"] for v in spec["variants"]])
        if "tasks" in spec:  # each variant once per task (a crossed name: that task's only)
            crossed = {f"{t}-{v['name']}" for t in spec["tasks"] for v in spec["variants"]}
            wanted = [x for v in wanted for x in
                      ([v] if v in crossed else [f"{t}-{v}" for t in spec["tasks"]])]
        assert sorted(ev["variants"]) == sorted(wanted)
        for name, entry in ev["variants"].items():
            assert entry["label"] in md
            assert sorted(entry["per_seed"]) == sorted(map(str, summary["seeds"]))
            pooled = entry["pooled"]["splits"]["overall"]
            per_seed_n = sum(r["splits"]["overall"]["episodes"] + r["splits"]["overall"]["errors"]
                             for r in entry["per_seed"].values())
            assert pooled["episodes"] + pooled["errors"] == per_seed_n > 0
            lo, hi = pooled["wilson95"]
            assert lo - WILSON_SLACK <= pooled["success_rate"] <= hi + WILSON_SLACK
            assert pooled["successes"] == sum(r["splits"]["overall"]["successes"]
                                              for r in entry["per_seed"].values())
            split_n = (entry["pooled"]["splits"]["in_distribution"]["episodes"] +
                       entry["pooled"]["splits"]["novel"]["episodes"])
            assert split_n == pooled["episodes"]
            # Every task has stages (tasks/stages/): the pooled funnel counts the same episodes,
            # its last stage is the success count, and the summary has the stage table.
            funnel = entry["pooled"]["funnels"]["overall"]
            assert funnel["episodes"] == pooled["episodes"]
            assert funnel["stages"][-1]["reached"]["successes"] == pooled["successes"]
        assert "Task stages (pooled over seeds" in md
    for fig in summary["figures"]:
        assert (out / fig).stat().st_size > 0, fig
    # every stage names the commit that produced it (this checkout's, possibly modified)
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=12", "HEAD"],
                          capture_output=True, text=True, check=True).stdout.strip()
    assert summary["commits"] and all(c.split("+")[0] == head for c in summary["commits"])
    assert f"`{summary['commits'][0]}`" in md
    # one progress line per stage, with a rate and an ETA for the stages that ran
    stage_lines = [l for l in stdout.splitlines() if l.startswith("[")]
    assert len(stage_lines) == len(summary["stages"])
    assert all("ETA" in l for l, s in zip(stage_lines, summary["stages"]) if s["ran"])


@pytest.mark.parametrize("study", STUDIES, ids=[s.stem for s in STUDIES])
def test_what_a_study_run_writes_names_no_path_of_this_machine(study, quick_runs):
    """A study's output folder is committed: its summary, stages and the suite runs' copies
    (the server's metadata in policy_metadata.json and the scorecards) name files relative to
    the checkout or by their place in the cache ("models/<key>/model.pt", "reports/<tag>"),
    though this run's study file is given by its absolute path and its cache is outside the
    checkout."""
    out, cache, _ = quick_runs[study.stem]
    files = [out / "summary.json", out / "stages.json", *sorted(out.glob("suite/*/*.json"))]
    for f in files:
        for s in json_strings(json.loads(f.read_text())):
            assert not s.startswith("/") and str(cache) not in s and str(ROOT) not in s, \
                f"{f.relative_to(out)}: {s}"
    summary = json.loads(files[0].read_text())
    assert summary["file"] == f"experiments/{study.name}"
    for ev in summary["evals"].values():
        for entry in ev["variants"].values():
            if "report_dir" in entry:
                assert entry["report_dir"].startswith("reports/")
                assert (cache / entry["report_dir"] / "report.json").is_file()


def test_a_second_run_does_no_work(quick_runs):
    out, cache, _ = quick_run_of(quick_runs, "novel_position")
    first = json.loads((out / "summary.json").read_text())
    proc = run(ROOT / "experiments" / "novel_position.json", out, cache)
    assert ran(out) == [], proc.stdout
    again = json.loads((out / "summary.json").read_text())
    assert again["evals"] == first["evals"]


def test_changing_one_variant_reruns_only_that_variant(quick_runs, tmp_path):
    out, cache, _ = quick_run_of(quick_runs, "novel_position")
    spec = json.loads((ROOT / "experiments" / "novel_position.json").read_text())
    changed = next(v for v in spec["variants"] if v["name"] == "axis_cue")
    changed.setdefault("train", {})["shift"] = 2  # not a key the quick patch sets
    study = tmp_path / "novel_position.json"
    study.write_text(json.dumps(spec))
    run(study, out, cache)
    seeds = spec["quick"]["seeds"]
    assert ran(out) == sorted([f"train axis_cue seed {s}" for s in seeds] +
                              [f"eval novel axis_cue seed {s}" for s in seeds])


def test_a_harness_edit_rerecords_the_demos_and_finds_the_checkpoints_again(
        quick_runs, tmp_path, monkeypatch):
    """Checkpoints are keyed by their data's content: after an edit of the harness sources
    (simulated: the digest of HARNESS_SOURCES changes) the demonstrations and evaluations run
    again, every checkpoint is found in the cache, and the rerun episodes end as before."""
    from axisbench.experiments import run as run_mod
    from axisbench.experiments import study as study_mod
    _, cache, _ = quick_run_of(quick_runs, "novel_position")
    st = study_mod.load_study(ROOT / "experiments" / "novel_position.json", quick=True)
    before = {s.name: s for s in run_mod.Runner(st, cache, BINARY, 2).stages}  # as run
    edited = tmp_path / "cache"
    shutil.copytree(cache, edited)
    real = study_mod.tree_digest
    monkeypatch.setattr(study_mod, "tree_digest", lambda folders, suffixes=None: real(
        folders, suffixes) + ("+edited" if tuple(folders) == run_mod.HARNESS_SOURCES else ""))
    runner = run_mod.Runner(st, edited, BINARY, 2)
    runner.execute()
    ran_now = {}
    for s in runner.stages:
        ran_now.setdefault(s.kind, []).append(s.ran)
    assert all(ran_now["demos"]) and all(ran_now["runs"]), ran_now
    assert not any(ran_now["models"]), ran_now
    for s in runner.stages:
        if s.kind != "runs":
            continue
        assert before[s.name].done, s.name
        old = before[s.name].dir / "run" / "episodes.jsonl"
        ends = [{r["index"]: (r["success"], r["steps"], r["actions_hash"]) for r in
                 map(json.loads, f.read_text().splitlines())} for f in
                (old, s.dir / "run" / "episodes.jsonl")]  # lines in the order episodes ended
        assert ends[0] == ends[1], s.name


def test_a_study_runs_a_seed_or_a_variant_at_a_time(tmp_path):
    """--seeds and --variants keep those training seeds' or variants' stages (the same keys as in
    the whole run) and refuse a seed or variant the study does not have, naming the ones it
    has."""
    study = ROOT / "experiments" / "tasks_single_view.json"

    def stages(*extra):
        proc = subprocess.run(["/usr/bin/python3", str(RUN), str(study), "--dry-run", "--binary",
                               BINARY, "--cache", str(tmp_path), *extra], capture_output=True,
                              text=True, timeout=60, env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})
        assert proc.returncode == 0, proc.stderr
        return [line.split("] ", 1)[1] for line in proc.stdout.splitlines() if "] " in line]

    whole, part = stages(), stages("--seeds", "1")
    assert part and set(part) < set(whole)
    assert all(" seed 1:" in x for x in part if x.startswith(("train", "eval")))
    assert {x for x in whole if " seed 1:" in x} <= set(part)
    part = stages("--variants", "baseline", "--seeds", "1,2")
    assert part and set(part) < set(whole)
    assert all("-baseline seed " in x and " seed 0:" not in x for x in part
               if x.startswith(("train", "eval")))
    assert {x for x in whole if "-baseline seed " in x and " seed 0:" not in x} <= set(part)
    for flag, value, message in (
            ("--seeds", "7", "--seeds: no training seed 7 (the study has 0, 1, 2)"),
            ("--variants", "rays", "--variants: no variant named 'rays' (the study has baseline, "
                                   "plucker, axis_cue)")):
        proc = subprocess.run(["/usr/bin/python3", str(RUN), str(study), "--dry-run", flag, value,
                               "--binary", BINARY], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr


def test_the_dataset_digest_reads_the_content_not_the_file(tmp_path):
    """Two recordings of one recipe have one digest (though HDF5 writes times into the file);
    one changed value, or one attribute, changes it."""
    import h5py
    from axisbench.experiments.study import dataset_digest
    files = []
    for name in ("a", "b"):
        files.append(tmp_path / f"{name}.hdf5")
        subprocess.run([BINARY, "demo", "--task", str(ROOT / "tasks" / "pick_up_bowl.json"),
                        "--episodes", "1", "--seed", "3", "--out",
                        str(files[-1])], check=True, capture_output=True, timeout=300)
    assert dataset_digest(files[0]) == dataset_digest(files[1])
    changed = tmp_path / "c.hdf5"
    shutil.copy(files[0], changed)
    with h5py.File(changed, "r+") as f:
        f["data/demo_0/actions"][0, 0] += 1e-6
    assert dataset_digest(changed) != dataset_digest(files[0])
    shutil.copy(files[0], changed)
    with h5py.File(changed, "r+") as f:
        f["data/demo_0"].attrs["seed"] = 1
    assert dataset_digest(changed) != dataset_digest(files[0])


def test_a_bad_study_key_is_named(tmp_path):
    spec = json.loads((ROOT / "experiments" / "novel_position.json").read_text())
    spec["variants"][0]["cuez"] = []
    study = tmp_path / "bad.json"
    study.write_text(json.dumps(spec))
    proc = run(study, tmp_path / "out", tmp_path / "cache", check=False)
    assert proc.returncode == 2
    assert "variants[0]: unknown key 'cuez'" in proc.stderr
    assert not (tmp_path / "out").exists()


SUITE_STUDY = ROOT / "experiments" / "axisbench_v1_references.json"


def test_a_suite_study_routes_each_task_to_its_own_checkpoint_and_scores_the_suite(quick_runs):
    out, cache, _ = quick_run_of(quick_runs, SUITE_STUDY.stem)
    spec = json.loads(SUITE_STUDY.read_text())
    summary = json.loads((out / "summary.json").read_text())
    suite_file = ROOT / spec["suite"]["file"]
    frozen = json.loads(suite_file.with_name(suite_file.stem + ".frozen.json").read_text())
    axes = spec["quick"]["suite"]["axes"]
    suite = json.loads(suite_file.read_text())
    share = spec["suite"].get("share", {})  # a task answered by another's checkpoint
    tasks = sorted({share.get(t, t) for a in axes for t in suite["axes"][a]["tasks"]})
    assert any(t in share for a in axes for t in suite["axes"][a]["tasks"])
    # only the tasks the suite's axes run (less the shared ones) are recorded and trained
    assert sorted(summary["expert"]) == tasks
    stages = json.loads((out / "stages.json").read_text())
    model_key = {s["name"]: s["key"] for s in stages if s["kind"] == "models"}
    assert len(model_key) == len(tasks) * len(spec["variants"])
    entries = summary["suite"]["entries"]
    assert sorted(entries) == sorted(f"{v['name']}_seed0" for v in spec["variants"])
    ids = None
    md = (out / "summary.md").read_text()
    for v in spec["variants"]:
        e = entries[f"{v['name']}_seed0"]
        d = out / e["dir"]
        card = json.loads((d / "scorecard.json").read_text())
        assert card["suite"]["sha256"] == frozen["sha256"] == summary["suite"]["sha256"]
        assert card["suite"]["file"] == spec["suite"]["file"]  # no host path on the card
        assert card["label"] == e["label"] and e["label"] in md
        # the shard's episodes, paired across the variants by id, all on the quick axes
        got = sorted(card["outcomes"])
        assert got and all(i.split("/")[0] in axes for i in got)
        assert ids is None or got == ids
        ids = got
        assert e["episodes"]["done"] == len(got) < e["episodes"]["total"]
        assert not e["ranked"] and e["headline"] is None  # a shard of one axis is incomplete
        # one route per task, each serving that task's own checkpoint of this variant, and
        # every task of the shard's episodes reached its route
        routes = json.loads((d / "policy_metadata.json").read_text())["routes"]
        assert sorted(routes) == sorted(tasks)
        for t, meta in routes.items():
            key = model_key[f"train {t}-{v['name']} seed 0"]
            assert meta["checkpoint"] == f"models/{key}/model.pt"  # by its key, not its path
            assert (cache / meta["checkpoint"]).is_file()
            assert meta["cues"] == v["cues"]
        episode_tasks = {share.get(i.split("/")[1], i.split("/")[1]) for i in got}
        assert {t for t, s in e["serve"].items() if s.get("queries", 0) > 0} == episode_tasks
    board = (out / "suite" / "leaderboard.md").read_text()
    assert all(entries[k]["label"] in board for k in entries)


def test_a_suite_study_names_a_task_it_lacks_and_an_unfrozen_suite(tmp_path):
    spec = json.loads(SUITE_STUDY.read_text())
    del spec["tasks"]["open_drawer"]
    bad = tmp_path / "lacks.json"
    bad.write_text(json.dumps(spec))
    proc = run(bad, tmp_path / "out", tmp_path / "cache", check=False)
    assert proc.returncode == 2
    assert "suite: the suite's task 'open_drawer' is not one of the study's tasks" in proc.stderr
    unfrozen = tmp_path / "unfrozen_suite.json"
    unfrozen.write_text((ROOT / "suites" / "axisbench_v1.json").read_text())
    spec = json.loads(SUITE_STUDY.read_text())
    spec["suite"]["file"] = str(unfrozen)
    bad.write_text(json.dumps(spec))
    proc = run(bad, tmp_path / "out", tmp_path / "cache", check=False)
    assert proc.returncode == 2
    assert "suite.file: not a frozen suite" in proc.stderr and "suite freeze" in proc.stderr
    assert not (tmp_path / "out").exists()
    # two routed tasks with one prompt: one server routed by it could answer only one of them
    spec = json.loads(SUITE_STUDY.read_text())
    del spec["suite"]["share"]
    spec["datasets"]["pick_up_bowl"] = dict(spec["datasets"]["pick_up_bowl_lift"],
                                            task="tasks/pick_up_bowl.json")
    spec["tasks"]["pick_up_bowl"] = spec["tasks"]["pick_up_bowl_lift"]
    spec["quick"]["suite"]["axes"] = ["nominal"]  # which has both tasks
    bad.write_text(json.dumps(spec))
    proc = run(bad, tmp_path / "out", tmp_path / "cache", check=False)
    assert proc.returncode == 2
    assert ("the suite's tasks 'pick_up_bowl' and 'pick_up_bowl_lift' share the prompt "
            "'pick up the black bowl'") in proc.stderr and "suite.share" in proc.stderr


def test_the_task_studies_are_picked_up():
    tasks = {s.stem for s in ALL_STUDIES if "tasks" in json.loads(s.read_text())}
    assert tasks >= {"tasks_single_view", "tasks_multi_view"}


def without(settings, patch):
    """`settings` less the keys the --quick patch overrides (at every level)."""
    return {k: without(v, patch) if isinstance(v, dict) else v
            for k, v in settings.items() if k not in patch}


def holds(settings, part):
    """Whether every key of `part` (nested: a DP's frozen_encoder settings) has its value in
    `settings`."""
    return all(holds(settings.get(k, {}), v) if isinstance(v, dict) else settings.get(k) == v
               for k, v in part.items())


@pytest.mark.parametrize("study", TASK_STUDIES, ids=[s.stem for s in TASK_STUDIES])
def test_task_study_summarises_each_task_with_the_expert_beside_it(study, quick_runs):
    out, _, _ = quick_runs[study.stem]
    spec = json.loads(study.read_text())
    summary = json.loads((out / "summary.json").read_text())
    md = (out / "summary.md").read_text()
    episodes = spec["quick"]["datasets"]["episodes"]
    for name, expert in summary["expert"].items():
        # every expert episode of the demo stage counted, the Wilson interval around its rate
        assert expert["episodes"] == episodes, name
        assert expert["wilson95"][0] - WILSON_SLACK <= expert["success_rate"] <= expert["wilson95"][1] + WILSON_SLACK
    bases = [v["name"] for v in spec["variants"]]
    for e in spec.get("evals", []):
        tasks = summary["evals"][e["name"]]["tasks"]
        evaluated = summary["evals"][e["name"]]["variants"]
        assert list(tasks) == [t for t in spec["tasks"]
                               if any(n.startswith(f"{t}-") for n in evaluated)]
        assert f"tasks_{e['name']}.png" in summary["figures"]
        for t, entry in tasks.items():
            assert list(entry["variants"]) == bases
            assert entry["baseline"] == bases[0]
            assert entry["expert"] == summary["expert"][spec["tasks"][t].get("dataset", t)]
            for b, x in entry["variants"].items():  # the crossed variant's pooled counts
                pooled = summary["evals"][e["name"]]["variants"][f"{t}-{b}"]["pooled"]
                assert x["overall"] == pooled["splits"]["overall"]
            # the task's own settings reached every variant of it
            settings = spec["tasks"][t]
            for b in bases:
                v = summary["variants"][f"{t}-{b}"]
                kept = without(settings.get("train", {}), spec["quick"].get("train", {}))
                assert (kept or not settings.get("train")) and holds(v["train"], kept), \
                    (t, b, v["train"])
                own = next(x for x in spec["variants"] if x["name"] == b).get("sweep", {})
                assert v["sweep"]["replan_steps"] == own.get(
                    "replan_steps", settings.get("sweep", {}).get("replan_steps"))
            # the settings cell names the learner and its training length
            text = tables.settings_text(entry["settings"])
            assert f"| {entry['label']} | {text} |" in md
            first = summary["variants"][f"{t}-{bases[0]}"]["train"]
            if first.get("policy") == "dp":
                assert f"Diffusion Policy, {first['steps']} gradient steps" in text
            elif len({summary["variants"][f"{t}-{b}"]["train"].get("steps") for b in bases}) > 1:
                assert "gradient steps per variant" in text  # a learning curve's columns
            else:
                assert ("epochs" in text or "gradient steps" in text) and \
                    f"chunk {entry['settings']['chunk']}" in text
            base_rate = entry["variants"][bases[0]]["overall"]["success_rate"]
            assert entry["baseline_near_zero"] == (base_rate <= read.NEAR_ZERO_RATE)
            note = f"**{entry['label']}: no evidence for or against the cue.**"
            cues = {tuple(summary["variants"][f"{t}-{b}"]["cues"]) for b in bases}
            assert entry["compares_cues"] == (len(cues) > 1)
            assert (note in md) == (entry["baseline_near_zero"] and entry["compares_cues"])
            if note in md:  # the expert's rate stated in the same note
                line = next(l for l in md.splitlines() if note in l)
                assert tables.cell(entry["expert"]) in line


def test_a_task_study_runs_a_task_at_a_time_from_the_same_cache(quick_runs):
    study = ROOT / "experiments" / "tasks_multi_view.json"
    out, cache, _ = quick_run_of(quick_runs, study.stem)
    task = list(json.loads(study.read_text())["tasks"])[1]
    proc = subprocess.run(["/usr/bin/python3", str(RUN), str(study), "--quick", "--cache", str(cache),
                           "--binary", BINARY, "--tasks", task, "--dry-run"],
                          capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert proc.returncode == 0, proc.stderr
    lines = [l for l in proc.stdout.splitlines() if l.startswith("[")]
    # its demos, its two variants' training and evaluation, every one already cached
    assert len(lines) == 1 + 2 * 2 and all(": cached (" in l for l in lines), proc.stdout
    assert all(task in l for l in lines), proc.stdout
    bad = subprocess.run(["/usr/bin/python3", str(RUN), str(study), "--quick", "--tasks", "cook",
                          "--dry-run", "--binary", BINARY], capture_output=True, text=True)
    assert bad.returncode == 2 and "--tasks: no task named 'cook'" in bad.stderr


def section(md, heading):
    """The lines of `md` under `heading` up to the next heading of its level."""
    lines = md.splitlines()
    i = lines.index(heading)
    j = next((k for k in range(i + 1, len(lines)) if lines[k].startswith("## ")), len(lines))
    return lines[i:j]


def merge(study, out, *parts):
    return subprocess.run(["/usr/bin/python3", str(RUN), str(study), "--quick", "--binary", BINARY,
                           "--out", str(out), "--merge", *map(str, parts)],
                          capture_output=True, text=True, timeout=RUN_TIMEOUT_S)


def test_parts_of_a_task_study_merge_into_the_summary_of_the_whole(quick_runs, tmp_path):
    """A study run in two parts (--tasks), each summary in its own folder, joined by --merge
    without any cache: the same numbers, per-task tables and stages as the whole run's."""
    study = ROOT / "experiments" / "tasks_multi_view.json"
    whole, cache, _ = quick_run_of(quick_runs, study.stem)
    tasks = list(json.loads(study.read_text())["tasks"])
    parts = []
    for i, chosen in enumerate((tasks[:1], tasks[1:])):
        parts.append(tmp_path / f"part{i}")
        run(study, parts[-1], cache, "--tasks", ",".join(chosen))
    merged = tmp_path / "merged"
    proc = merge(study, merged, *parts)
    assert proc.returncode == 0, proc.stderr
    a = json.loads((whole / "summary.json").read_text())
    b = json.loads((merged / "summary.json").read_text())
    assert b["expert"] == a["expert"]
    assert list(b["variants"]) == list(a["variants"])
    for e in a["evals"]:
        assert b["evals"][e]["tasks"] == a["evals"][e]["tasks"]
        assert b["evals"][e]["variants"] == a["evals"][e]["variants"]
    assert sorted(s["key"] for s in b["stages"]) == sorted(s["key"] for s in a["stages"])
    assert sorted(b["figures"]) == sorted(a["figures"])
    for fig in b["figures"]:
        assert (merged / fig).stat().st_size > 0
    md_a, md_b = ((d / "summary.md").read_text() for d in (whole, merged))
    for e in json.loads(study.read_text())["evals"]:
        heading = f"## {e['label']}: per task"
        assert section(md_b, heading) == section(md_a, heading)
        assert section(md_b, f"## {e['label']}") == section(md_a, f"## {e['label']}")
    assert (merged / "summary.html").stat().st_size > 0

    # what does not fit is named, and nothing is written
    proc = merge(study, tmp_path / "half", parts[1])
    assert proc.returncode == 2 and "no part holds " + f"{tasks[0]}-" in proc.stderr
    proc = merge(study, tmp_path / "twice", parts[0], parts[0], parts[1])
    assert proc.returncode == 2 and "is in both" in proc.stderr
    changed = tmp_path / "changed"
    changed.mkdir()
    s0 = json.loads((parts[0] / "summary.json").read_text())
    train = s0["variants"][f"{tasks[0]}-baseline"]["train"]
    train["epochs"] = train.get("epochs", 1) + 1
    (changed / "summary.json").write_text(json.dumps(s0))
    proc = merge(study, tmp_path / "other", changed, parts[1])
    assert proc.returncode == 2 and "ran with other settings" in proc.stderr
    assert not any((tmp_path / d).exists() for d in ("half", "twice", "other"))


def test_demo_facts_count_every_expert_episode(tmp_path):
    # What `axisbench demo --facts` writes (DemoSummary::ToJson, tests/demo/demo_test.cpp).
    path = tmp_path / "demo.json"
    interval = [0.8, 0.97]  # the C++'s Wilson interval, passed through as it is
    path.write_text(json.dumps({"episodes": 40, "kept": 37, "failed": 3, "demos_per_min": 60.0,
                                "wall_s": 40.0,
                                "expert": {"episodes": 40, "successes": 37, "success_rate": 0.925,
                                           "wilson95": interval}}))
    facts = read.demo_facts(path)
    assert (facts["successes"], facts["episodes"], facts["kept"]) == (37, 40, 37)
    assert facts["wilson95"] == interval
    assert read.demo_facts(tmp_path / "missing.json") == {}


def test_grouped_bar_chart_draws_each_rate_and_keeps_the_legend_inside(tmp_path):
    colours_rgb = [(90, 90, 90), (40, 110, 220), (40, 160, 60), (200, 120, 30)]
    series = [("baseline (RGB)", [(1.0, 0.9, 1.0), (0.0, 0.0, 0.1)]),
              ("Plucker rays (RGB + rays)", [(0.5, 0.4, 0.6), (0.0, 0.0, 0.1)]),
              ("AxisGuide (RGB + cue)", [(0.25, 0.2, 0.3), (None, 0, 0)]),
              ("expert (demos)", [(1.0, 0.9, 1.0), (1.0, 0.9, 1.0)])]
    name = figures.bar_chart(tmp_path / "bars.png", "t", ["task_a", "task_b"], series)
    img = __import__("cv2").imread(str(tmp_path / name))[:, :, ::-1]  # RGB

    black = np.all(img == 0, axis=2).sum(axis=1)
    axis_y = int(np.argmax(black))  # the x axis: the longest black row

    def rows_of(colour):
        hit = np.all(img == np.array(colour, np.uint8), axis=2)
        return np.nonzero(hit.any(axis=1))[0]

    bars = {}
    for (label, _), colour in zip(series, colours_rgb):
        rows = rows_of(colour)
        # its legend swatch, below the axis, inside the image
        assert (rows > axis_y).any(), f"{label}: its legend entry fell off the image"
        bars[label] = rows[rows < axis_y]
    # bars rise from the axis in proportion to the rate (1.0, 0.5, 0.25 of the same height)
    full = axis_y - bars["baseline (RGB)"].min()
    PIXEL_SLACK = 1  # rounding of a bar's top
    assert abs((axis_y - bars["Plucker rays (RGB + rays)"].min()) - full / 2) <= PIXEL_SLACK
    assert abs((axis_y - bars["AxisGuide (RGB + cue)"].min()) - full / 4) <= PIXEL_SLACK
    assert full > 200  # the plot area's height, px


def table_after(md, heading):
    """The rows of the Markdown table that follows the line `heading`: lists of cells."""
    lines = md.splitlines()
    i = lines.index(heading) + 2  # a blank line, then the header
    rows = []
    for line in lines[i:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def synthetic_run(run, rates_by_azimuth, n):
    """A run directory of a sweep without a grid (pick_up_bowl, one perturbation level) with n
    episodes per azimuth, the first round(rate * n) successful, all in distribution."""
    run.mkdir(parents=True)
    sweep = {"name": "angles", "azimuth_offsets_deg": sorted(rates_by_azimuth),
             "perturbations": [{}], "repeats": n, "seed": 0}
    (run / "config.json").write_text(json.dumps({"task_file": "tasks/pick_up_bowl.json",
                                                 "sweep": sweep}))
    episodes = [{"index": j * n + i, "cell": [0, 0], "xy": [0.5, 0.2], "azimuth_offset_deg": a,
                 "perturbation_level": 0, "perturbation": {}, "in_distribution": True,
                 "success": i < round(rate * n), "steps": 1, "wall_s": 0.0,
                 "latency_ms": {"p50": 0.0}, "error": None}
                for j, (a, rate) in enumerate(sorted(rates_by_azimuth.items())) for i in range(n)]
    (run / "episodes.jsonl").write_text("".join(json.dumps(e) + "\n" for e in episodes))
    return run


def test_azimuth_tables_give_the_average_the_difference_and_the_spread_over_seeds(tmp_path):
    seeds = [0, 1]
    rates = {"base": {0: {-40.0: 0.5, 40.0: 1.0}, 1: {-40.0: 0.25, 40.0: 0.75}},
             "cue": {0: {-40.0: 0.75, 40.0: 1.0}, 1: {-40.0: 0.75, 40.0: 0.5}}}
    ev = {"label": "angles", "variants": {}, "references": {}}
    for name, by_seed in rates.items():
        runs = [synthetic_run(tmp_path / f"{name}_{s}", by_seed[s], 4) for s in seeds]
        per_seed = {str(s): read.breakdown(read.run_report(r, BINARY))
                    for s, r in zip(seeds, runs)}
        pooled = read.breakdown(read.pooled_report(runs, tmp_path / f"{name}_pooled",
                                                             name, BINARY))
        ev["variants"][name] = read.variant_entry(name + " label", per_seed, pooled, seeds)
    names = [{"name": "base"}, {"name": "cue"}]
    e = {"label": "angles", "sweep_json": {"perturbations": [{}]}}
    md = "\n".join(tables.eval_markdown(e, ev, names, seeds, {}))
    pooled = table_after(md, "Per camera azimuth offset (pooled over seeds):")
    assert pooled[0] == ["policy", "-40°", "+40°", "average"]
    # base: -40 pools 3/8, 40 pools 7/8; the average is the mean of the columns
    assert pooled[2][0] == "base label" and pooled[2][1].startswith("3/8 = 37.5%")
    assert pooled[2][3] == "62.5%" and pooled[3][3] == "75.0%"
    diff = table_after(md, "Difference from base label per camera azimuth offset (pooled, "
                           "percentage points):")
    assert diff[2] == ["cue label", "+37.5", "-12.5", "+12.5"]
    per_seed = table_after(md, "Per camera azimuth offset, per training seed (success rate; "
                               "mean ± sd over seeds):")
    sd = 100 * statistics.stdev([0.5, 0.25])
    assert per_seed[2][1] == f"50.0%, 25.0% (37.5% ± {sd:.1f})"
    assert ev["variants"]["cue"]["spread_azimuths"]["+40"]["per_seed"] == [1.0, 0.5]


def test_viewpoint_quick_run_has_the_angle_table_with_the_bowl_in_distribution(quick_runs):
    out, cache, _ = quick_run_of(quick_runs, "viewpoint")
    spec = json.loads((ROOT / "experiments" / "viewpoint.json").read_text())
    summary = json.loads((out / "summary.json").read_text())
    angles = ["%+.0f" % a for a in spec["quick"]["sweep"]["azimuth_offsets_deg"]]  # report.cpp's keys
    # One key format: summary.json's azimuth keys are report.json's (the C++'s).
    reports = sorted(cache.glob("runs/*/run/report.json"))
    assert reports
    for r in reports:
        assert sorted(json.loads(r.read_text())["per_azimuth"]) == sorted(angles)
    md = (out / "summary.md").read_text()
    rows = table_after(md, "Per camera azimuth offset (pooled over seeds):")
    assert rows[0] == ["policy"] + [f"{a}°" for a in angles] + ["average"]
    for name, entry in summary["evals"]["azimuths"]["variants"].items():
        assert summary["variants"][name]["views"] == ["front"]
        assert list(entry["pooled"]["azimuths"]) == angles
        # the pooled run holds every episode of every seed's sweep, counted by the C++
        pooled = json.loads((cache / entry["report_dir"] / "report.json").read_text())
        assert pooled["expected_episodes"] == pooled["overall"]["episodes"] + pooled["overall"]["errors"]
        assert list(pooled["per_azimuth"]) == sorted(angles)
        splits = entry["pooled"]["splits"]
        # the protocol: the bowl stays in the training distribution at every angle
        assert splits["in_distribution"]["episodes"] == splits["overall"]["episodes"] > 0
        row = next(r for r in rows[2:] if r[0] == entry["label"])
        mean = statistics.fmean(entry["pooled"]["azimuths"][a]["success_rate"] for a in angles)
        assert row[-1] == f"{100 * mean:.1f}%"


def test_dp_snapshots_of_one_run_are_evaluated_as_variants(tmp_path):
    """A DP variant writing snapshots, two variants evaluated on them (snapshot_of): one
    training stage, one evaluation each, each on its own checkpoint."""
    spec = json.loads((ROOT / "experiments" / "dp_curve.json").read_text())
    spec["name"] = "snap"
    spec["datasets"]["pick_place_bowl"].update(episodes=1, workers=1)
    spec["train"].update(image_size=24, batch_size=16, down_dims=[16, 32],
                         frozen_encoder={"image_size": 24, "epochs": 1, "chunk": 8})
    spec["variants"] = [
        {"name": "s2", "views": ["front"], "train": {"steps": 2, "snapshot_of": "s4"}},
        {"name": "s4", "views": ["front"], "train": {"steps": 4, "snapshots": [2]}}]
    spec["evals"][0]["overrides"].update(repeats=1, max_steps=4)
    spec["plots"] = []
    study = tmp_path / "snap.json"
    study.write_text(json.dumps(spec))
    proc = run_at_its_settings(study, tmp_path / "out", tmp_path / "cache")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    stages = json.loads((tmp_path / "out" / "stages.json").read_text())
    assert sorted(s["name"] for s in stages if s["kind"] == "models") == [
        "train s4 encoder (bc) seed 0", "train s4 seed 0"]
    served = {json.loads(p.read_text())["name"]: json.loads(p.read_text())["model_file"]
              for p in (tmp_path / "cache" / "runs").glob("*/done.json")}
    assert served == {"eval train_dist s2 seed 0": "model_step2.pt",
                      "eval train_dist s4 seed 0": "model.pt"}
    # A snapshot the run does not write is named.
    spec["variants"][0]["train"]["steps"] = 3
    study.write_text(json.dumps(spec))
    proc = dry_run(study)
    assert proc.returncode == 2 and "'s4' writes no snapshot at step 3" in proc.stderr


def test_bc_snapshots_of_one_run_are_evaluated_as_variants(tmp_path):
    """reference_curves' design at tiny scale: a BC variant trained for `steps` gradient steps
    writes snapshots, a variant evaluated on one of them (snapshot_of); one training stage, each
    evaluation on its own checkpoint, whose facts say how many steps it had."""
    spec = json.loads((ROOT / "experiments" / "reference_curves.json").read_text())
    spec["name"] = "bcsnap"
    task = next(iter(spec["datasets"]))
    spec["datasets"] = {task: dict(spec["datasets"][task], episodes=1, workers=1)}
    spec["tasks"] = {task: {}}
    spec["train"].update(image_size=24, batch_size=16)
    spec["variants"] = [
        {"name": "s2", "views": ["front"], "train": {"steps": 2, "snapshot_of": "s5"}},
        {"name": "s5", "views": ["front"], "train": {"steps": 5, "snapshots": [2]}}]
    spec["evals"][0]["overrides"] = {"repeats": 1, "max_steps": 4}
    spec["plots"] = []
    study = tmp_path / "bcsnap.json"
    study.write_text(json.dumps(spec))
    proc = run_at_its_settings(study, tmp_path / "out", tmp_path / "cache")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    stages = json.loads((tmp_path / "out" / "stages.json").read_text())
    assert [s["name"] for s in stages if s["kind"] == "models"] == [
        f"train {task}-s5 seed 0"]
    served = {json.loads(p.read_text())["name"]: json.loads(p.read_text())["model_file"]
              for p in (tmp_path / "cache" / "runs").glob("*/done.json")}
    assert served == {f"eval validation {task}-s2 seed 0": "model_step2.pt",
                      f"eval validation {task}-s5 seed 0": "model.pt"}
    model_dir = next((tmp_path / "cache" / "models").glob("*/model.pt")).parent
    snap = json.loads((model_dir / "model_step2.json").read_text())
    last = json.loads((model_dir / "model.json").read_text())
    assert (snap["steps"], snap["scheduled_steps"]) == (2, 5)
    assert (last["steps"], last["scheduled_steps"]) == (5, 5)
    # A snapshot past the run's end is refused before anything runs.
    spec["variants"][1]["train"]["snapshots"] = [2, 7]
    spec["variants"][0]["train"]["steps"] = 7
    study.write_text(json.dumps(spec))
    proc = dry_run(study)
    assert proc.returncode == 2, proc.stdout + proc.stderr and "7 is not below the run's 5 steps" in proc.stderr
    spec["variants"][1]["train"]["snapshots"] = [2]
    study.write_text(json.dumps(spec))
    proc = dry_run(study)
    assert proc.returncode == 2 and f"'{task}-s5' trains 5 steps, not 7" in proc.stderr


def test_a_multitask_variant_trains_one_model_on_every_tasks_data(quick_runs, tmp_path):
    """reference_multitask --quick: one training stage for the ten tasks (train_bc.py given all
    ten files, a model that knows each prompt), each evaluated task served that one model; a
    task with its own training settings is refused beside a multi-task variant."""
    out, cache, _ = quick_run_of(quick_runs, "reference_multitask")
    spec = json.loads((ROOT / "experiments" / "reference_multitask.json").read_text())
    stages = json.loads((out / "stages.json").read_text())
    models = [s for s in stages if s["kind"] == "models"]
    assert [s["name"] for s in models] == ["train mt_s15000 (multi-task, 10 datasets) seed 0"]
    log = (cache / "models" / models[0]["key"] / "log.txt").read_text()
    assert f"of {len(spec['tasks'])} tasks (10 files)" in log
    served = {json.loads(p.read_text())["meta"]["model"] for p in (cache / "runs").glob("*/done.json")}
    assert served == {models[0]["key"]}
    spec["tasks"]["close_pot"]["train"] = {"epochs": 3}
    study = tmp_path / "mt.json"
    study.write_text(json.dumps(spec))
    proc = dry_run(study)
    assert proc.returncode == 2 and "tasks.close_pot.train: one model for every task" in proc.stderr


def test_a_task_study_has_a_stage_table_per_task_under_its_own_stage_names(quick_runs):
    """reference_curves --quick: three tasks with three different stage lists, each task's rows
    under a header naming that task's stages (tasks/stages/TASK.json), in task order."""
    out, _, _ = quick_run_of(quick_runs, "reference_curves")
    spec = json.loads((ROOT / "experiments" / "reference_curves.json").read_text())
    lines = (out / "summary.md").read_text().splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("Task stages"))
    headers = []
    for i, l in enumerate(lines[start:], start):
        if l.startswith("## "):
            break
        if l.startswith("| policy | positions |"):
            headers.append((l, lines[i + 2]))  # the header and its first row
    assert len(headers) == len(spec["tasks"])
    for (header, first), task in zip(headers, spec["tasks"]):
        names = [st["name"] for st in
                 json.loads((ROOT / "tasks" / "stages" / f"{task}.json").read_text())["stages"]]
        assert header == "| policy | positions | " + " | ".join(names) + " | mean progress |"
        assert first.startswith(f"| {task}: ")
        assert first.count("|") == header.count("|")
