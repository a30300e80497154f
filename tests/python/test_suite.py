#!/usr/bin/python3
"""A small frozen suite through the real binary: every episode's outcome is a function of its
manifest line (one worker, two workers killed and resumed, two shards scored together, all
identical); a run against the real websocket server records provenance and the policy; a
second run into a running run's directory is refused (for `eval` as well); fingerprint
mismatches make a run unofficial, or stop it with --strict-fingerprints; bad input is one line,
exit 2 (1 for an unreachable server), and leaves no output directory."""

import json
import os
import pathlib
import signal
import subprocess
import time

import pytest
from conftest import BINARY, ROOT, harness_tree_clean, policy_server  # noqa: E402

KILL_AFTER = 3          # episodes recorded before the run is killed
RUN_TIMEOUT_S = 600
WAIT_S = 120            # for a run to record its first episodes

SUITE = {
    "name": "pytest_suite", "description": "a small suite for the tests", "seed": 11,
    "protocol": {"control_hz": 10, "image_size": [256, 256], "views": ["front", "wrist"],
                 "cues": ["axis_cue"], "cameras": True, "replan_steps": 4,
                 # the expert lifts the bowl in about 60 steps; 20 are too few to open the
                 # drawer, so the run holds successes and failures
                 "max_steps": {"pick_up_bowl": 120, "open_drawer": 20}},
    "axes": {
        "nominal": {"tasks": ["pick_up_bowl", "open_drawer"], "episodes": 2},
        "position": {"tasks": ["pick_up_bowl"], "episodes": 2, "workspace_center": [0.5, 0.0],
                     "workspace_extent": [0.5, 0.7], "region_margin": 0.03},
        "viewpoint": {"tasks": ["pick_up_bowl"], "azimuth_offsets_deg": [-40, 40],
                      "episodes": 1},
        "calibration": {"tasks": ["pick_up_bowl"], "episodes": 1,
                        "levels": [{"rotation_deg": 6, "translation_cm": 3},
                                   {"focal_pct": 10, "principal_px": 10}]}},
    "aggregation": {"headline": "mean_of_axes",
                    "axes": ["nominal", "position", "viewpoint", "calibration"],
                    "underpowered_halfwidth": 0.1}}
EPISODES = 4 + 2 + 2 + 2


def ab(*args, **kw):
    return subprocess.run([str(BINARY), *map(str, args)], capture_output=True, text=True,
                          timeout=RUN_TIMEOUT_S, **kw)


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    d = tmp_path_factory.mktemp("suite")
    f = d / "pytest_suite.json"
    f.write_text(json.dumps(SUITE, indent=1))
    p = ab("suite", "freeze", "--suite", f)
    assert p.returncode == 0, p.stderr
    assert f"{EPISODES} episodes" in p.stdout
    return f


def records(out):
    """id -> what an episode's outcome is: success, steps, success step, the actions' hash."""
    recs = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    ids = [r["id"] for r in recs]
    assert len(ids) == len(set(ids)), "an episode was recorded twice"
    return {r["id"]: (r["success"], r["steps"], r["success_step"], r["actions_hash"], r["error"])
            for r in recs}


def wait_for_lines(path, n, proc):
    deadline = time.monotonic() + WAIT_S
    while time.monotonic() < deadline:
        if path.exists() and len(path.read_text().splitlines()) >= n:
            return
        assert proc.poll() is None, "the run ended before it could be interrupted"
        time.sleep(0.05)
    raise AssertionError(f"{path}: fewer than {n} records after {WAIT_S} s")


def test_outcomes_are_a_function_of_the_manifest_line(suite, tmp_path):
    one = tmp_path / "one"
    p = ab("suite", "run", "--suite", suite, "--policy", "expert", "--out", one, "--quiet")
    assert p.returncode == 0, p.stderr
    a = records(one)
    assert len(a) == EPISODES
    successes = sum(r[0] for r in a.values())
    assert 0 < successes < EPISODES, f"want successes and failures, got {successes}"
    assert all(r[4] is None for r in a.values())

    # Two workers, killed after a few episodes, then resumed into the same directory.
    two = tmp_path / "two"
    cmd = [str(BINARY), "suite", "run", "--suite", str(suite), "--policy", "expert",
           "--out", str(two), "--workers", "2", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    wait_for_lines(two / "episodes.jsonl", KILL_AFTER, proc)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert len(records(two)) < EPISODES
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert p.returncode == 0, p.stderr
    assert records(two) == a

    # Two shards, scored together.
    shards = [tmp_path / f"shard_{i}" for i in range(2)]
    for i, d in enumerate(shards):
        p = ab("suite", "run", "--suite", suite, "--policy", "expert", "--out", d,
               "--shard", f"{i}/2", "--quiet")
        assert p.returncode == 0, p.stderr
    assert {**records(shards[0]), **records(shards[1])} == a
    p = ab("suite", "score", *shards, "--label", "expert")
    assert p.returncode == 0, p.stderr
    card = json.loads((shards[0] / "scorecard.json").read_text())
    assert card["complete"] and card["episodes"] == {"done": EPISODES, "total": EPISODES}
    assert card["outcomes"] == {i: r[0] for i, r in a.items()}
    one_card = json.loads((one / "scorecard.json").read_text())  # written by `suite run`
    assert one_card["outcomes"] == card["outcomes"]


def test_a_run_against_the_server_records_what_it_ran_on(suite, tmp_path):
    out = tmp_path / "zero"
    with policy_server("--policy", "zero", "--max-batch", "2") as url:
        p = ab("suite", "run", "--suite", suite, "--policy", url, "--out", out, "--batch", "2",
               "--workers", "2", "--quiet")
    assert p.returncode == 0, p.stderr
    recs = records(out)
    assert len(recs) == EPISODES and not any(r[0] for r in recs.values())
    run = json.loads((out / "suite_run.json").read_text())
    frozen = json.loads(suite.with_name("pytest_suite.frozen.json").read_text())
    assert run["suite"]["sha256"] == frozen["sha256"]
    clean = harness_tree_clean()
    assert run["official"] is clean
    tree = run["provenance"]["harness_tree"]
    assert tree["clean"] is clean
    assert tree["commit"] == run["provenance"]["commit"].removesuffix("-dirty")
    if clean:
        assert run["unofficial_reasons"] == []
    else:  # a working copy being edited: its cards are not ranked, and say which files
        assert len(run["unofficial_reasons"]) == 1, run["unofficial_reasons"]
        assert run["unofficial_reasons"][0].startswith("harness tree modified (")
        assert tree["modified"][0] in run["unofficial_reasons"][0]
    assert run["constants"] == SUITE["protocol"]
    assert run["counts"] == {"nominal": {"pick_up_bowl": 2, "open_drawer": 2},
                             "position": {"pick_up_bowl": 2}, "viewpoint": {"pick_up_bowl": 2},
                             "calibration": {"pick_up_bowl": 2}}
    prov = run["provenance"]
    assert prov["physics"].startswith("Bullet ")
    assert "GL" in prov["renderer"] and "renderer" in prov["renderer"]
    assert len(prov["commit"].split("-")[0]) == 40 or prov["commit"] == "unknown"
    assert run["policy"]["metadata"]["policy"] == "zero"
    assert all(d["mean_abs_diff"] == 0 for d in run["fingerprints"]["render"])
    card = json.loads((out / "scorecard.json").read_text())
    assert card["ranked"] is clean and card["axes"]["nominal"]["k"] == 0


def test_a_server_that_says_which_keys_it_reads_gets_those_alone(suite, tmp_path):
    # Every task of the run sends the advertised keys and no other (issue 34, item 1).
    out, keys_file = tmp_path / "keys", tmp_path / "received.json"
    keys = ["prompt", "observation/state"]
    with policy_server("--policy", "zero", "--observation-keys", ",".join(keys),
                       "--record-keys", keys_file) as url:
        p = ab("suite", "run", "--suite", suite, "--policy", url, "--out", out, "--axes",
               "nominal", "--quiet")
    assert p.returncode == 0, p.stderr
    assert set(json.loads(keys_file.read_text())) == set(keys)
    assert len(records(out)) == 4
    run = json.loads((out / "suite_run.json").read_text())
    assert run["policy"]["metadata"]["observation_keys"] == keys


def test_a_second_run_into_a_running_runs_directory_is_refused(suite, tmp_path):
    out = tmp_path / "busy"
    with policy_server("--policy", "zero", "--latency-ms", "200") as url:
        first = subprocess.Popen([str(BINARY), "suite", "run", "--suite", str(suite), "--policy",
                                  url, "--out", str(out), "--quiet"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wait_for_lines(out / "episodes.jsonl", 1, first)
        second = ab("suite", "run", "--suite", suite, "--policy", url, "--out", out, "--quiet")
        assert second.returncode == 2
        lines = second.stderr.strip().splitlines()
        assert len(lines) == 1 and f"another run is writing there (pid {first.pid})" in lines[0]
        # `eval` holds its directory the same way.
        eval_out = tmp_path / "eval"
        args = ["eval", "--task", ROOT / "tasks/pick_up_bowl.json", "--sweep",
                ROOT / "tasks/sweeps/quickstart.json", "--policy", url, "--out", eval_out,
                "--quiet", "--limit", "2"]
        e1 = subprocess.Popen([str(BINARY), *map(str, args)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + WAIT_S
        while not (eval_out / ".lock").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        e2 = ab(*args)
        assert e2.returncode == 2 and "another run is writing there" in e2.stderr, e2.stderr
        e1.wait(timeout=RUN_TIMEOUT_S)
        first.kill()
        first.wait()
    assert e1.returncode == 0, e1.stderr
    assert len((eval_out / "episodes.jsonl").read_text().splitlines()) == 2  # not 4


def test_a_fingerprint_mismatch_is_reported(suite, tmp_path):
    d = tmp_path / "copy"
    d.mkdir()
    for f in suite.parent.glob("pytest_suite*"):
        target = d / f.name
        if f.is_dir():
            target.mkdir()
            for g in f.iterdir():
                (target / g.name).write_bytes(g.read_bytes())
        else:
            target.write_bytes(f.read_bytes())
    frozen_file = d / "pytest_suite.frozen.json"
    frozen = json.loads(frozen_file.read_text())
    frozen["fingerprint"]["physics"][0]["state"][0] += 0.01  # another end state
    frozen_file.write_text(json.dumps(frozen))
    copy = d / "pytest_suite.json"
    with policy_server("--policy", "zero") as url:
        strict = tmp_path / "strict"
        p = ab("suite", "run", "--suite", copy, "--policy", url, "--out", strict,
               "--strict-fingerprints", "--quiet")
        assert p.returncode == 2 and not strict.exists()
        assert "physics fingerprint: pick_up_bowl" in p.stderr and "not run" in p.stderr
        out = tmp_path / "unofficial"
        p = ab("suite", "run", "--suite", copy, "--policy", url, "--out", out, "--quiet",
               "--axes", "viewpoint")
    assert p.returncode == 0, p.stderr
    assert "unofficial: physics fingerprint: pick_up_bowl" in p.stdout
    run = json.loads((out / "suite_run.json").read_text())
    assert run["official"] is False
    assert len(run["unofficial_reasons"]) == (1 if harness_tree_clean() else 2)
    card = json.loads((out / "scorecard.json").read_text())
    assert card["ranked"] is False
    assert card["episodes"] == {"done": 2, "total": EPISODES}  # --axes: incomplete too


def test_bad_input_is_one_line_and_leaves_nothing(suite, tmp_path):
    out = tmp_path / "out"

    def refused(args, code=2, needle=""):
        p = ab(*args)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == code, p.stderr
        assert len(lines) == 1 and needle in lines[0], p.stderr
        assert not out.exists()

    with policy_server("--policy", "zero") as url:
        refused(["suite", "run", "--suite", suite, "--policy", url, "--out", out,
                 "--axes", "lighting"], needle="has no axis \"lighting\"")
        refused(["suite", "run", "--suite", tmp_path / "none.json", "--policy", url,
                 "--out", out], needle="no such suite file")
    with policy_server("--policy", "zero", "--observation-keys",
                       "prompt,observation/image_plucker") as url:
        refused(["suite", "run", "--suite", suite, "--policy", url, "--out", out],
                needle="reads \"observation/image_plucker\" (its metadata's observation_keys), "
                       "which suite task ")
    with policy_server("--policy", "zero") as url:
        # An edited manifest.
        d = tmp_path / "edited"
        d.mkdir()
        for f in suite.parent.glob("pytest_suite*"):
            if f.is_file():
                (d / f.name).write_bytes(f.read_bytes())
        m = d / "pytest_suite.episodes.jsonl"
        m.write_text(m.read_text().replace('"replan_steps":4', '"replan_steps":8', 1))
        refused(["suite", "run", "--suite", d / "pytest_suite.json", "--policy", url,
                 "--out", out], needle="was the manifest edited?")
    refused(["suite", "run", "--suite", suite, "--policy", "ws://127.0.0.1:9",
             "--connect-timeout", "1", "--out", out], code=1,
            needle="cannot reach the policy server at ws://127.0.0.1:9")
