"""What the Python tests share: the checkout's paths (axisbench.paths, the package on pytest's
pythonpath from pytest.ini), the reference policy server on a free port, and the rule for
tests that need a system component (Slurm, Chromium)."""

import contextlib
import os
import pathlib
import select
import subprocess

import pytest

from axisbench.paths import BINARY, PYTHON, ROOT, SCRIPTS  # noqa: F401 (shared)
from axisbench import numerics

# Before any test module imports torch: in-process model code (bc_model) computes as the pinned
# trainer and server subprocesses do.
numerics.pin()

START_TIMEOUT_S = 60.0  # until serve_policy.py prints its address (torch imports are slow)
STOP_TIMEOUT_S = 20.0


@contextlib.contextmanager
def policy_server(*args, start_timeout_s=START_TIMEOUT_S):
    """scripts/serve_policy.py ARGS on a free loopback port; yields its ws:// url and stops it."""
    proc = subprocess.Popen([PYTHON, str(SCRIPTS / "serve_policy.py"),
                             "--port", "0", *map(str, args)], stdout=subprocess.PIPE, text=True)
    try:
        ready, _, _ = select.select([proc.stdout], [], [], start_timeout_s)
        assert ready, "serve_policy.py printed no address"
        yield proc.stdout.readline().split()[-1]
    finally:
        proc.terminate()
        proc.wait(timeout=STOP_TIMEOUT_S)


def require(condition, reason):
    """Skips the test unless `condition`; fails instead where AXISBENCH_REQUIRE_SYSTEM_TESTS=1
    (CI, which installs every package, so there a missing component is a failure)."""
    if condition:
        return
    if os.environ.get("AXISBENCH_REQUIRE_SYSTEM_TESTS") == "1":
        pytest.fail(f"{reason} (AXISBENCH_REQUIRE_SYSTEM_TESTS=1: this test must run)")
    pytest.skip(reason)
