"""What a served policy is: infer(obs) -> dict, infer_batch(list) -> list of dicts (default:
infer per entry), reset(), metadata(), stats() and close(); and what a learned policy adds (its
checkpoint, loaded by one of this package's model modules, and its inference times). Add a
policy to axisbench.serve.policies.POLICIES to serve it."""

import importlib
import sys
import time

import numpy as np

from axisbench.paths import portable


class BasePolicy:
    """A policy: infer(obs) -> dict holding "actions"; reset() forgets episode state."""

    name = "base"

    def __init__(self, args):
        self.action_dim = args.action_dim
        self.chunk = args.chunk  # None: one action of shape (action_dim,)

    def action_shape(self):
        return (self.action_dim,) if self.chunk is None else (self.chunk, self.action_dim)

    def metadata(self) -> dict:
        return {
            "policy": self.name,
            "action_dim": self.action_dim,
            "action_horizon": 1 if self.chunk is None else self.chunk,
            "server": "axisbench scripts/serve_policy.py",
        }

    def infer(self, obs: dict) -> dict:
        raise NotImplementedError

    def infer_batch(self, observations: list) -> list:
        """One reply per observation, in order."""
        return [self.infer(obs) for obs in observations]

    def reset(self) -> None:
        pass

    def close(self) -> None:
        """Called once when the server stops."""

    def stats(self) -> dict:
        """What the server reports of its run when it stops (serve_policy --stats)."""
        return {"policy": self.name}


class LearnedPolicy(BasePolicy):
    """A policy served from --checkpoint through one of this package's model modules
    (`MODULE`, whose `PREDICTOR` class loads it): the checkpoint's files in the metadata, and
    the time each query's inference took in the statistics and the line printed on stop."""

    MODULE = PREDICTOR = None
    INFERENCE = "preprocessing + forward"  # what the inference times cover

    def __init__(self, args):
        super().__init__(args)
        self.batch_invariant = args.batch_invariant
        self.model, self.predictor = self.load_predictor(args)
        self.action_dim = self.model.ACTION_DIM
        self.infer_ms = []

    def load_predictor(self, args):
        """(module, module.PREDICTOR(args.checkpoint)): the module pins the CPU kernels and
        imports torch; a missing or wrong-kind checkpoint exits with one line."""
        if args.checkpoint is None:
            raise SystemExit(f"serve_policy: --policy {self.name} needs --checkpoint")
        module = importlib.import_module(f"axisbench.{self.MODULE}")
        module.torch.set_num_threads(args.threads)
        try:
            loaded = getattr(module, self.PREDICTOR)(args.checkpoint)
        except ValueError as e:
            raise SystemExit(f"serve_policy: --policy {self.name}: {e}") from None
        # Named as paths.portable names them: the metadata travels into scorecards.
        self.checkpoint_file = portable(args.checkpoint)
        demos = loaded.checkpoint.get("train", {}).get("demos_file")  # a list: multi-task
        self.demos_file = ([portable(d) for d in demos] if isinstance(demos, list) else
                           portable(demos) if demos else "")
        return module, loaded

    def observation_keys(self) -> list:
        """The observation keys the checkpoint reads (bc_model.observation_keys)."""
        return self.model.observation_keys(self.predictor.config)

    def metadata(self):
        """With the checkpoint served and the demonstrations it learned (paths.portable's
        names: relative to the checkout, a study cache's "models/<key>/model.pt", or a file
        name and a note; never this machine's absolute path), and the observation keys it
        reads ("observation_keys": the harness then renders and sends only those)."""
        return {**super().metadata(), "checkpoint": self.checkpoint_file,
                "demos_file": self.demos_file, "observation_keys": self.observation_keys()}

    def timed(self, infer, n):
        """infer()'s result; its time, shared by the `n` queries it answered, recorded."""
        start = time.monotonic()
        out = infer()
        elapsed = (time.monotonic() - start) * 1e3
        self.infer_ms.extend([elapsed / n] * n)
        return out

    def extra_stats(self) -> dict:
        """A policy's own statistics, after the query count."""
        return {}

    def extra_line(self, stats) -> str:
        """What the line printed on stop says of extra_stats, before the inference times."""
        return ""

    def stats(self):
        out = {**super().stats(), "queries": len(self.infer_ms), **self.extra_stats(),
               "numerics": self.model.numerics.provenance()}
        if self.infer_ms:
            ms = np.asarray(self.infer_ms)
            out.update(infer_ms_p50=float(np.median(ms)), infer_ms_p90=float(np.percentile(ms, 90)))
        return out

    def close(self):
        s = self.stats()
        if s["queries"]:
            print(f"serve_policy: {self.name}: {s['queries']} queries, {self.extra_line(s)}"
                  f"inference ({self.INFERENCE}) median {s['infer_ms_p50']:.2f} ms, "
                  f"p90 {s['infer_ms_p90']:.2f} ms", file=sys.stderr, flush=True)
