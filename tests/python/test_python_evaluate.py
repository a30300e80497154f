#!/usr/bin/python3
"""A Python policy evaluated without a socket (issue 33): axisbench.evaluate of the reference
oracle, called in this process, records the same episodes (outcomes, steps, actions hashes,
stages) and the same report figures as `axisbench eval` against scripts/serve_policy.py --policy
oracle; a batched callable gives the same again; axisbench.suite.run of a seeded policy on a
shard of a small frozen suite scores exactly as `axisbench suite run` against the server. A
policy that raises fails its episodes with its message, as a server's error does."""

import json
import pathlib
import subprocess


import pytest
from conftest import (BINARY, PYTHON, ROOT, episode_outcomes, eval_run,  # noqa: E402
                      policy_server)

from axisbench import paths

TASK = ROOT / "tasks/pick_up_bowl.json"
# Six bowl positions the oracle reaches in 12-20 steps: with 18 allowed, four succeed and two
# fail.
SWEEP = {"name": "python_eval_test",
         "grid": {"object": "bowl", "center": [0.55, 0.0], "extent": [0.3, 0.5], "nx": 2, "ny": 3},
         "max_steps": 18, "replan_steps": 1, "observation": {"privileged": True}}
ORACLE = ("--policy", "oracle", "--target", "bowl")
RUN_TIMEOUT_S = 300
SUITE = {
    "name": "python_suite", "description": "a small suite for the Python module's test", "seed": 5,
    "protocol": {"control_hz": 10, "image_size": [256, 256], "views": ["front", "wrist"],
                 "cues": ["axis_cue"], "cameras": True, "replan_steps": 2,
                 "max_steps": {"pick_up_bowl": 12}},
    "axes": {"nominal": {"tasks": ["pick_up_bowl"], "episodes": 2},
             "viewpoint": {"tasks": ["pick_up_bowl"], "azimuth_offsets_deg": [-30, 30],
                           "episodes": 1}},
    "aggregation": {"headline": "mean_of_axes", "axes": ["nominal", "viewpoint"],
                    "underpowered_halfwidth": 0.1}}

native_built = any(paths.NATIVE_DIR.glob("_native*.so"))
pytestmark = pytest.mark.skipif(not (native_built and pathlib.Path(BINARY).exists()),
                                reason="the axisbench binary or Python module is not built")


def reference_policy(*args):
    """A policy of the reference server (axisbench.serve), made as serve_policy.py makes it."""
    from axisbench.serve.cli import parse_args
    from axisbench.serve.policies import make_policy
    return make_policy(parse_args([*args, "--port", "0"]))


def stable(report):
    """A report's figures, without what differs between any two runs (times, the machine, the
    policy's address)."""
    drop = {"timing", "machine", "config", "policy", "wall_s", "latency_ms", "created",
            "summary", "provenance", "run_dirs", "dirs"}
    if isinstance(report, dict):
        return {k: stable(v) for k, v in report.items() if k not in drop and "_ms" not in k
                and "wall" not in k and "per_min" not in k}
    if isinstance(report, list):
        return [stable(v) for v in report]
    return report


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "sweep.json"
    path.write_text(json.dumps(SWEEP))
    return path


@pytest.fixture(scope="module")
def command_run(sweep, tmp_path_factory):
    out = tmp_path_factory.mktemp("command") / "run"
    with policy_server(*ORACLE) as url:
        code, err = eval_run(TASK, sweep, out, url, timeout=RUN_TIMEOUT_S)
    assert code == 0, err
    return out


def records(out):
    return {r["index"]: {k: r[k] for k in ("success", "success_at_end", "steps", "actions_hash",
                                           "error", "stages", "furthest_stage") if k in r}
            for r in map(json.loads, (out / "episodes.jsonl").read_text().splitlines())}


def test_evaluate_of_the_oracle_in_process_records_what_eval_through_the_socket_does(
        sweep, command_run, tmp_path):
    import axisbench
    oracle = reference_policy(*ORACLE)
    out = tmp_path / "python"
    report = axisbench.evaluate(lambda obs: oracle.infer(obs)["actions"], task=TASK, sweep=sweep,
                                out=out, privileged=False)
    want = episode_outcomes(command_run)
    assert len(want) == 6
    assert {s for s, *_ in want.values()} == {True, False}  # the sweep holds both outcomes
    assert episode_outcomes(out) == want
    assert records(out) == records(command_run)
    assert report["summary"]["ran"] == 6
    command_report = json.loads((command_run / "report.json").read_text())
    # The policy's metadata aside (a lambda says nothing of itself; the server its frame).
    assert report.pop("policy_metadata")["server"] == "axisbench Python module (in process)"
    assert command_report.pop("policy_metadata")["server"] == "axisbench scripts/serve_policy.py"
    assert stable(report) == stable(command_report)
    config = json.loads((out / "config.json").read_text())
    assert config["policy"] == "in-process"


def test_a_batched_callable_and_an_infer_object_give_the_same_episodes(sweep, command_run,
                                                                       tmp_path):
    import axisbench
    oracle = reference_policy(*ORACLE)
    calls = []

    def batched(observations):
        calls.append(len(observations))
        return [r["actions"] for r in oracle.infer_batch(observations)]

    axisbench.evaluate(batched, task=TASK, sweep=sweep, out=tmp_path / "batched", batch=2)
    assert max(calls) == 2
    assert records(tmp_path / "batched") == records(command_run)
    axisbench.evaluate(oracle, task=TASK, sweep=sweep, out=tmp_path / "infer")
    assert records(tmp_path / "infer") == records(command_run)
    metadata = json.loads((tmp_path / "infer/policy_metadata.json").read_text())
    assert metadata["policy"] == "oracle" and metadata["action_dim"] == 7


def test_a_policy_that_raises_fails_its_episodes_with_its_message(sweep, tmp_path):
    import axisbench

    def broken(obs):
        raise KeyError("no such key in my model")

    with pytest.raises(RuntimeError, match="stopped early"):
        axisbench.evaluate(broken, task=TASK, sweep=sweep, out=tmp_path / "run")
    errors = [json.loads(l)["error"] for l in (tmp_path / "run/episodes.jsonl").read_text().splitlines()]
    assert errors and all("no such key in my model" in e for e in errors), errors
    # Ctrl-C in the policy stops the run (recording what it finished) and reaches the caller.
    oracle = reference_policy(*ORACLE)
    calls = []

    def interrupted(obs):
        calls.append(1)
        if len(calls) == 30:  # in the second or third episode
            raise KeyboardInterrupt
        return oracle.infer(obs)["actions"]

    with pytest.raises(KeyboardInterrupt):
        axisbench.evaluate(interrupted, task=TASK, sweep=sweep, out=tmp_path / "stopped")
    assert len(calls) == 30
    done = (tmp_path / "stopped/episodes.jsonl").read_text().splitlines()
    assert 1 <= len(done) < 6 and all(json.loads(l)["error"] is None for l in done)
    with pytest.raises(ValueError, match="no_such_sweep"):
        axisbench.evaluate(broken, task=TASK, sweep=tmp_path / "no_such_sweep.json",
                           out=tmp_path / "other")
    with pytest.raises(TypeError, match="callable"):
        axisbench.evaluate(42, task=TASK, sweep=sweep, out=tmp_path / "other")
    assert not (tmp_path / "other").exists()


SUITE_RUN = """
import json, sys
sys.path.insert(0, {python!r})
import axisbench
from axisbench.serve.cli import parse_args
from axisbench.serve.policies import make_policy
noise = make_policy(parse_args(["--policy", "noise", "--seed", "3", "--scale", "0.02", "--port", "0"]))
card = axisbench.suite.run(lambda obs: noise.infer(obs)["actions"], suite={suite!r}, out={out!r},
                           shard="0/2")
print(json.dumps(card["summary"]))
"""


def test_a_suite_shard_from_python_scores_as_the_commands(tmp_path):
    suite = tmp_path / "python_suite.json"
    suite.write_text(json.dumps(SUITE, indent=1))
    p = subprocess.run([BINARY, "suite", "freeze", "--suite", suite], capture_output=True,
                       text=True, timeout=RUN_TIMEOUT_S)
    assert p.returncode == 0, p.stderr
    # The server's noise policy is never reset (a socket's policy is not): one stream over the
    # shard's episodes in order, as the callable below without reset() gets it.
    with policy_server("--policy", "noise", "--seed", "3", "--scale", "0.02") as url:
        p = subprocess.run([BINARY, "suite", "run", "--suite", suite, "--policy", url, "--out",
                            tmp_path / "command", "--shard", "0/2", "--quiet"],
                           capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert p.returncode == 0, p.stderr
    # In a process of its own: the fingerprint check forks (axisbench.suite's docstring).
    p = subprocess.run([PYTHON, "-c", SUITE_RUN.format(python=str(ROOT / "python"),
                                                      suite=str(suite),
                                                      out=str(tmp_path / "python"))],
                       capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout.splitlines()[-1])
    assert summary["ran"] == 2 and summary["errors"] == 0
    assert records(tmp_path / "python") == records(tmp_path / "command")
    cards = [json.loads((tmp_path / d / "scorecard.json").read_text()) for d in ("command", "python")]
    # The card's label names the policy: the server's address, or "in-process".
    assert cards[1].pop("label") == "in-process" and cards[0].pop("label").startswith("ws://")
    assert stable(cards[1]) == stable(cards[0])
    assert cards[1]["official"] == cards[0]["official"]


def test_bench_python_runs_at_tiny_settings_and_writes_its_figures(tmp_path):
    """The benchmark's code path only (figures at this size mean nothing; docs/benchmarks.md
    says how to run it)."""
    from conftest import SCRIPTS
    out = tmp_path / "bench.json"
    p = subprocess.run([PYTHON, SCRIPTS / "bench_python.py", "--image-size", "32", "--steps", "3",
                        "--envs", "2", "--threads", "2", "--episodes", "1", "--episode-steps",
                        "2", "--repeats", "1", "--json", out],
                       capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert p.returncode == 0, p.stderr
    r = json.loads(out.read_text())
    for k in ("env_steps_per_s", "vector_env_steps_per_s", "evaluate_episodes_per_min",
              "socket_eval_episodes_per_min"):
        assert r[k] > 0, k
    assert r["settings"]["threads"] == 2
