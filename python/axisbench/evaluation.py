"""axisbench.evaluate: `axisbench eval` with a Python callable as the policy, asked in this
process (no socket, no encoding): the evaluator's own episode loop (C++ rollout::RunEvaluation,
one worker in this process), the same episodes.jsonl, config.json and report.json (with its
heatmaps) as the command writes, resumable with the same `out`.

    def policy(obs):                 # one observation (the wire keys) -> actions
        return np.zeros(7, np.float32)   # (7,) or (H, 7), or {"actions": ...}
    report = axisbench.evaluate(policy, task="tasks/pick_up_bowl.json",
                                sweep="tasks/sweeps/smoke.json", out="results/run1")

With batch=K above 1, the policy is called with a list of up to K observations and returns one
answer per observation (the command's --batch: each worker holds 2 x K episodes). A policy's
reset() (if it has one) runs before each episode of an unbatched run; its metadata() (if it has
one) is recorded as a server's metadata (policy_metadata.json, the report's policy_metadata). A
Python exception in the policy fails its episode, recorded as the episode's error, as a server's
error is. A policy of axisbench.serve (an object with infer()) may be passed as it is."""

import json
import pathlib

from axisbench import native


def _policy_callable(policy):
    """A reference server policy (axisbench.serve: infer(obs) -> {"actions": ...}) as a
    callable; any other callable as it is."""
    if callable(policy):
        return policy
    if hasattr(policy, "infer"):
        return _ServedPolicy(policy)
    raise TypeError(f"policy: expected a callable (obs -> actions) or an object with infer(), "
                    f"got {type(policy).__name__}")


class _ServedPolicy:
    """A policy of axisbench.serve (infer, infer_batch, reset, name) as a callable."""

    def __init__(self, policy):
        self.policy = policy
        self.name = getattr(policy, "name", type(policy).__name__)

    def __call__(self, obs):
        if isinstance(obs, list):
            return self.policy.infer_batch(obs)
        return self.policy.infer(obs)

    def reset(self):
        self.policy.reset()

    def metadata(self):
        return self.policy.metadata()


def evaluate(policy, *, task, sweep, out, privileged=False, cues=None, batch=1, shard="0/1",
             limit=-1, progress=False):
    """Runs the sweep's episodes of `task` against `policy` into the run directory `out` and
    returns its report.json as a dict (with "summary": the counts of this call). `cues`: the
    names sent (as eval --cues). Raises ValueError for a bad task, sweep or option (the message
    names it), RuntimeError when the run stopped early (after recording what it finished)."""
    fn = _policy_callable(policy)
    summary = native.load().evaluate(
        fn, task=str(task), sweep=str(sweep), out=str(out), privileged=bool(privileged),
        cues=None if cues is None else list(cues), batch=int(batch), shard=str(shard),
        limit=int(limit), progress=bool(progress))
    report = json.loads((pathlib.Path(out) / "report.json").read_text())
    report["summary"] = summary
    return report
