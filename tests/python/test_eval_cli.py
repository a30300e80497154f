#!/usr/bin/python3
"""`axisbench eval` as a new user first meets it with a wrong command line (issue 13, part 5):
what can be checked is checked before any worker starts or any file is written, and the last
line on stderr is the real cause, never a progress line."""

import os
import pathlib
import socket
import subprocess

import pytest
from conftest import BINARY, ROOT, policy_server as server  # noqa: E402

TASK = str(ROOT / "tasks/pick_up_bowl.json")
SWEEP = str(ROOT / "tasks/sweeps/pick_up_bowl_4x4.json")
RUN_TIMEOUT_S = 300

pytestmark = pytest.mark.skipif(not pathlib.Path(BINARY).exists(), reason="axisbench is not built")


def run_eval(out, policy, *extra):
    """Runs eval with its progress line on (no --quiet); returns (exit code, stderr lines)."""
    p = subprocess.run([BINARY, "eval", "--task", TASK, "--sweep", SWEEP, "--policy", policy,
                        "--out", str(out), *extra], capture_output=True, text=True,
                        timeout=RUN_TIMEOUT_S)
    return p.returncode, p.stderr.splitlines(), p.stdout


def free_port():
    """A loopback port nothing listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("url,why", [
    ("http://localhost:8000", "expected ws://host[:port][/path]"),
    ("localhost:8000", "expected ws://host[:port][/path]"),
    ("wss://localhost:8000", "wss:// (TLS) is not supported"),
    ("ws://:8000", "no host"),
    ("ws://localhost:99999", "bad port"),
])
def test_a_malformed_policy_url_exits_2_naming_the_flag_and_creates_nothing(tmp_path, url, why):
    out = tmp_path / "run"
    code, err, stdout = run_eval(out, url)
    assert code == 2, err
    assert len(err) == 1, err  # one line: no worker, no progress line
    assert err[-1].startswith("axisbench: error: --policy"), err
    assert f'"{url}"' in err[-1] and why in err[-1], err
    assert stdout == ""
    assert not out.exists()


def test_bad_options_and_input_files_exit_2_and_create_nothing(tmp_path):
    out = tmp_path / "run"
    url = f"ws://127.0.0.1:{free_port()}"
    for extra, expected in [(["--connect-timeout", "0"], "--connect-timeout must be positive"),
                            (["--request-timeout", "-1"], "--request-timeout must be positive"),
                            (["--shard", "3/2"], "--shard"),
                            (["--limit", "-5"], "--limit")]:
        code, err, _ = run_eval(out, url, *extra)
        assert code == 2 and len(err) == 1 and expected in err[-1], (extra, err)
        assert not out.exists(), extra
    p = subprocess.run([BINARY, "eval", "--task", str(tmp_path / "missing.json"), "--sweep", SWEEP,
                        "--policy", url, "--out", str(out)], capture_output=True, text=True,
                       timeout=RUN_TIMEOUT_S)
    assert p.returncode == 2 and "missing.json" in p.stderr.splitlines()[-1], p.stderr
    assert not out.exists()
    afile = tmp_path / "a_file"
    afile.write_text("x")
    code, err, _ = run_eval(afile, url)
    assert code == 2 and "is not a directory" in err[-1], err


@pytest.mark.parametrize("workers", ["1", "2"])
def test_no_server_listening_says_so_last_and_creates_nothing(tmp_path, workers):
    out = tmp_path / "run"
    url = f"ws://127.0.0.1:{free_port()}"
    code, err, _ = run_eval(out, url, "--connect-timeout", "1", "--workers", workers)
    assert code == 1, err
    assert len(err) == 1, err  # no worker's line above it, no progress line below it
    last = err[-1]
    assert last.startswith("axisbench: error: cannot reach the policy server at " + url), last
    assert "--connect-timeout 1 s" in last and "Connection refused" in last, last
    assert not out.exists()


def test_a_worker_that_gives_up_ends_with_its_reason_after_the_progress_line(tmp_path):
    # Every reply has a NaN action: each episode ends in an error, so each worker stops after
    # three in a row. The cause is the last line; the final progress line comes before it.
    out = tmp_path / "run"
    with server("--policy", "zero", "--fault", "nan", "--fault-count", "1000") as url:
        code, err, _ = run_eval(out, url, "--workers", "2")
    assert code == 1, err
    last = err[-1]
    assert last.startswith("axisbench: error: eval stopped early: worker 0: 3 episodes in a row "
                           "ended in an error (last: "), err
    assert "NaN in actions" in last and "(another worker failed too)" in last, last
    assert "rerun with the same --out" in last, last
    assert err[-2].startswith("eval: 6/16 done"), err  # the final progress line, before it
    assert not any("worker" in line for line in err[:-1]), err
    assert len((out / "episodes.jsonl").read_text().splitlines()) == 6


@pytest.mark.parametrize("stages,needles", [
    ([{"name": "reach", "predicate": {"type": "near", "object": "bowl"}},
      {"name": "contact", "predicate": "success"}], ['"reach"', 'unknown success type "near"']),
    ([{"name": "reach", "predicate": {"type": "tcp_near", "object": "cup", "radius": 0.1}},
      {"name": "contact", "predicate": "success"}], ['"reach"', "no object named 'cup'"]),
    ([{"name": "grasp", "predicate": {"type": "grasped", "articulated": "cabinet"}},
      {"name": "contact", "predicate": "success"}], ['"grasp"', "no articulated object named 'cabinet'"]),
    ([], ["the stage list is empty"]),
    ([{"name": "reach", "predicate": {"type": "tcp_near", "object": "bowl", "radius": 0.1}}],
     ['"reach"', "the last stage must be the task's success"]),
])
def test_a_bad_stage_file_exits_2_naming_the_file_and_the_stage(tmp_path, stages, needles):
    """The task's stage file (tasks/stages/<task>.json beside the task file) is read before the
    server is asked or anything is written: one line naming the file and the stage, exit 2."""
    import json
    task = tmp_path / "tasks" / "pick_up_bowl.json"
    (tmp_path / "tasks" / "stages").mkdir(parents=True)
    task.write_text(pathlib.Path(TASK).read_text())
    bad = tmp_path / "tasks" / "stages" / "pick_up_bowl.json"
    bad.write_text(json.dumps({"stages": stages}))
    out = tmp_path / "run"
    p = subprocess.run([BINARY, "eval", "--task", str(task), "--sweep", SWEEP, "--policy",
                        f"ws://127.0.0.1:{free_port()}", "--out", str(out)],
                       capture_output=True, text=True, timeout=RUN_TIMEOUT_S,
                       env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})
    err = p.stderr.splitlines()
    assert p.returncode == 2 and len(err) == 1, p.stderr
    assert str(bad) in err[0] and all(n in err[0] for n in needles), err[0]
    assert not out.exists()
