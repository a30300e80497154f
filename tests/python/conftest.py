"""What the Python tests share: the checkout's paths (axisbench.paths, the package on pytest's
pythonpath from pytest.ini), the reference policy server on a free port, and the rule for
tests that need a system component (Slurm, Chromium)."""

import contextlib
import os

import pytest

from axisbench.paths import BINARY, PYTHON, ROOT, SCRIPTS  # noqa: F401 (shared)
from axisbench import numerics
from axisbench.serve.launch import START_TIMEOUT_S, ReferenceServer

# Before any test module imports torch: in-process model code (bc_model) computes as the pinned
# trainer and server subprocesses do.
numerics.pin()

@contextlib.contextmanager
def policy_server(*args, start_timeout_s=START_TIMEOUT_S):
    """scripts/serve_policy.py ARGS on a free loopback port (axisbench.serve.launch); yields its
    ws:// url and stops it."""
    with ReferenceServer(args, start_timeout_s=start_timeout_s) as server:
        yield server.url


def harness_tree_clean():
    """Whether the checkout the binary was built from has no change outside results/ (tracked
    or untracked): what makes a suite run official (core::DescribeSourceTree). A fresh clone,
    as CI runs, is clean; a working copy being edited is not, and its cards are unofficial."""
    import subprocess
    out = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain=v1"],
                         capture_output=True, text=True)
    if out.returncode != 0:
        return False
    return all(line[3:].strip('"').startswith("results/")
               for line in out.stdout.splitlines() if len(line) > 3)


def json_strings(obj):
    """Every string in a JSON-like value (dicts, lists, tuples), keys included: where a test
    looks for a host path."""
    if isinstance(obj, dict):
        return [s for k, v in obj.items() for s in [str(k), *json_strings(v)]]
    if isinstance(obj, (list, tuple)):
        return [s for v in obj for s in json_strings(v)]
    return [obj] if isinstance(obj, str) else []


def require(condition, reason):
    """Skips the test unless `condition`; fails instead where AXISBENCH_REQUIRE_SYSTEM_TESTS=1
    (CI, which installs every package, so there a missing component is a failure)."""
    if condition:
        return
    if os.environ.get("AXISBENCH_REQUIRE_SYSTEM_TESTS") == "1":
        pytest.fail(f"{reason} (AXISBENCH_REQUIRE_SYSTEM_TESTS=1: this test must run)")
    pytest.skip(reason)


def demo_observation(obs, t):
    """The policy observation of step t of a demonstration's obs group (axisbench demo's HDF5
    keys), both views with their axis cues, as the harness sends it."""
    import numpy as np
    return {
        "observation/image": obs["agentview_rgb"][t],
        "observation/wrist_image": obs["eye_in_hand_rgb"][t],
        "observation/image_axis_cue": obs["agentview_axis_cue"][t],
        "observation/wrist_image_axis_cue": obs["eye_in_hand_axis_cue"][t],
        "observation/state": np.concatenate([obs["ee_pos"][t], obs["ee_ori"][t],
                                             obs["gripper_states"][t]]).astype(np.float32),
    }


def eval_run(task, sweep, out, url, *extra, timeout=300):
    """`axisbench eval` of `task` over the sweep file `sweep` against the server at `url`
    (quiet), -> (exit code, stderr lines)."""
    import subprocess
    p = subprocess.run([BINARY, "eval", "--task", str(task), "--sweep", str(sweep), "--policy",
                        url, "--out", str(out), "--quiet", *map(str, extra)],
                       capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stderr.splitlines()


def episode_outcomes(out):
    """{index: (success, steps, actions_hash, error)} of a run directory's episodes.jsonl."""
    import json
    recs = [json.loads(l) for l in (out / "episodes.jsonl").read_text().splitlines() if l]
    return {r["index"]: (r["success"], r["steps"], r["actions_hash"], r["error"]) for r in recs}
