"""The behaviour-cloning policy (--policy bc)."""

from axisbench.serve.policy import LearnedPolicy


class BCPolicy(LearnedPolicy):
    """The behaviour-cloning policy in --checkpoint (axisbench.train_bc; the network and its
    preprocessing are axisbench.bc_model's, shared with training). Replies with its action
    chunk: (7,) for a checkpoint trained with --chunk 1, else (H, 7). Stateless. torch is
    imported here only, so the other policies run without it; --threads torch threads."""

    name = "bc"
    MODULE, PREDICTOR = "bc_model", "Predictor"

    def __init__(self, args):
        super().__init__(args)
        self.chunk = self.predictor.config["chunk"]

    def metadata(self):
        meta = super().metadata()
        meta["bc_config"] = self.predictor.config
        meta["batch_invariant"] = self.batch_invariant
        meta["cues"] = [c["name"] for c in self.model.config_cues(self.predictor.config)]
        return meta

    def reply(self, actions):
        return {"actions": actions[0] if self.chunk == 1 else actions}

    def infer(self, obs):
        return self.reply(self.timed(lambda: self.predictor.infer(obs), 1))

    def infer_batch(self, observations):
        """One forward pass for the whole batch, or one per entry with --batch-invariant (the
        time of the batch is one query's)."""
        actions = self.timed(lambda: self.predictor.infer_batch(
            observations, one_pass=not self.batch_invariant), 1)
        return [self.reply(a) for a in actions]
