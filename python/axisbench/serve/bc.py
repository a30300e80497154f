"""The behaviour-cloning policy (--policy bc), with ACT's temporal ensembling as an option."""

import numpy as np

from axisbench.serve import streams
from axisbench.serve.policy import LearnedPolicy


class TemporalEnsemble:
    """ACT's temporal ensembling (Zhao et al. 2023): the policy is asked at every control step,
    each answer a chunk of H actions for this step and the next H - 1; the action executed at
    step t is the weighted mean of every stored chunk's action for t, weights exp(-m * i) with
    i = 0 the oldest chunk (m = 0: a plain mean; a larger m trusts the older predictions more,
    ACT's m = 0.01). A stream's chunks are those of its episode, forgotten when a new one
    starts."""

    def __init__(self, m: float):
        if not m >= 0:
            raise ValueError(f"temporal ensembling weight m must be >= 0, got {m}")
        self.m = float(m)

    def action(self, stream: dict, step: int, chunk: np.ndarray) -> np.ndarray:
        """The executed action at `step`, given this step's chunk (H, D); updates the stream."""
        kept = [(q, c) for q, c in stream.get("chunks", []) if q < step < q + len(c)]
        kept.append((step, np.asarray(chunk)))
        stream["chunks"] = kept
        actions = np.stack([c[step - q] for q, c in kept]).astype(np.float64)
        weights = np.exp(-self.m * np.arange(len(kept)))
        return (weights[:, None] * actions).sum(0) / weights.sum()


class BCPolicy(LearnedPolicy):
    """The behaviour-cloning policy in --checkpoint (axisbench.train_bc; the network and its
    preprocessing are axisbench.bc_model's, shared with training). Replies with its action
    chunk: (7,) for a checkpoint trained with --chunk 1, else (H, 7). Stateless, unless
    --temporal-ensemble M: then it replies with one action (7,), so the harness asks at every
    step, the temporal ensemble of the chunks it predicted for that step (TemporalEnsemble),
    kept per episode stream (streams.EpisodeStreams, a new episode at "observation/step" 0 or
    a step not after the stream's last; the key is required). torch is imported here only, so
    the other policies run without it; --threads torch threads."""

    name = "bc"
    MODULE, PREDICTOR = "bc_model", "Predictor"

    def __init__(self, args):
        super().__init__(args)
        self.model_chunk = self.predictor.config["chunk"]
        m = getattr(args, "temporal_ensemble", None)
        self.ensemble = None if m is None else TemporalEnsemble(m)
        if self.ensemble is not None and self.model_chunk < 2:
            raise SystemExit("serve_policy: --temporal-ensemble: the checkpoint predicts one "
                             "action a query (train it with --chunk H > 1)")
        self.streams = streams.EpisodeStreams()
        self.chunk = 1 if self.ensemble else self.model_chunk

    def metadata(self):
        meta = super().metadata()
        meta["bc_config"] = self.predictor.config
        meta["batch_invariant"] = self.batch_invariant
        meta["cues"] = [c["name"] for c in self.model.config_cues(self.predictor.config)]
        if self.ensemble is not None:
            meta["temporal_ensemble"] = self.ensemble.m
            meta["required_keys"] = [streams.STEP_KEY]
            meta["optional_keys"] = [streams.EPISODE_KEY]
        return meta

    def observation_keys(self):
        """The checkpoint's inputs; with the ensemble, the step and episode keys its streams
        need."""
        keys = super().observation_keys()
        if self.ensemble is not None:
            keys += [streams.STEP_KEY, streams.EPISODE_KEY]
        return keys

    def reset(self):
        self.streams.clear()

    def reply(self, actions, obs=None, position=0):
        if self.ensemble is not None:
            step = streams.step_of(obs)
            if step is None:
                raise ValueError(f"--temporal-ensemble needs {streams.STEP_KEY} in every "
                                 f"observation")
            stream = self.streams.stream(obs, position)
            if streams.new_episode_by_step(obs, stream) is not False:
                stream.clear()
            stream["step"] = step
            return {"actions": self.ensemble.action(stream, step, actions).astype(np.float32)}
        return {"actions": actions[0] if self.chunk == 1 else actions}

    def infer(self, obs):
        return self.reply(self.timed(lambda: self.predictor.infer(obs), 1), obs)

    def infer_batch(self, observations):
        """One forward pass for the whole batch, or one per entry with --batch-invariant (the
        time of the batch is one query's)."""
        actions = self.timed(lambda: self.predictor.infer_batch(
            observations, one_pass=not self.batch_invariant), 1)
        return [self.reply(a, obs, i) for i, (a, obs) in enumerate(zip(actions, observations))]
