"""axisbench.suite.run: `axisbench suite run` with a Python callable as the policy, asked in
this process: the same fingerprint checks, suite_run.json, episodes.jsonl and scorecard.json
(score::WriteScorecard) as the command, so a suite run from Python scores and ranks like any
other. The policy is as axisbench.evaluate takes it; each observation's `prompt` names its task.

Run it before making environments in the same process, or in a process of its own: the
fingerprint check renders in a forked child, which must not inherit a live EGL context."""

import json
import pathlib

from axisbench import native
from axisbench.evaluation import _policy_callable


def run(policy, *, suite, out, axes=(), batch=1, shard="0/1", progress=False,
        strict_fingerprints=False):
    """Runs the suite's episodes (of `axes`, all if empty; the shard i/N) against `policy` into
    `out` and returns its scorecard.json as a dict (with "summary": this call's counts and
    whether the card is official)."""
    fn = _policy_callable(policy)
    summary = native.load().suite_run(fn, suite=str(suite), out=str(out), axes=list(axes),
                                      batch=int(batch), shard=str(shard),
                                      progress=bool(progress),
                                      strict_fingerprints=bool(strict_fingerprints))
    path = pathlib.Path(out) / "scorecard.json"
    card = json.loads(path.read_text()) if path.is_file() else {}
    card["summary"] = summary
    return card
