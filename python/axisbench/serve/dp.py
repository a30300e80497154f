"""The Diffusion Policy (--policy dp), which keeps each episode's previous observation."""

import numpy as np

from axisbench.serve import streams
from axisbench.serve.policy import LearnedPolicy


class DPPolicy(LearnedPolicy):
    """The Diffusion Policy in --checkpoint (train_bc.py --policy dp; network, sampler and
    preprocessing are axisbench.dp_model's). Replies with the n_action_steps (8) executed actions
    of each prediction, shape (8, 7), so the harness asks again every 8 steps (sweep
    replan_steps 0 or 8; the checkpoint pairs frames that far apart).

    Observation horizon 2: the server keeps each stream's previous observation features (a
    stream is one episode: streams.EpisodeStreams). A stream's first query repeats its
    observation. The harness sends no reset over the wire, so a new episode is
    seen by: the optional integer key "observation/step" being 0 (or not after the previous
    one); else the TCP standing at the training demonstrations' start pose (within
    DP_START_TOLERANCE_M of it: every episode starts there, and a robot that has not left it
    since sees the same state and scene anyway) or jumping more than DP_MAX_TRAVEL_M from the
    previous query's."""

    name = "dp"
    DP_START_TOLERANCE_M = 0.002
    DP_MAX_TRAVEL_M = 0.5
    MODULE, PREDICTOR = "dp_model", "DPPredictor"
    INFERENCE = "preprocessing + sampler"

    def __init__(self, args):
        super().__init__(args)
        self.chunk = self.predictor.config["n_action_steps"]
        stats = self.predictor.stats
        self.start_tcp = stats.get("start_tcp")
        self.start_tolerance = self.DP_START_TOLERANCE_M + float(stats.get("start_spread", 0.0))
        self.streams = streams.EpisodeStreams()
        self.new_episodes = 0

    def metadata(self):
        meta = super().metadata()
        meta["dp_config"] = self.predictor.config
        meta["cues"] = [c["name"] for c in
                        self.model.bc_model.config_cues(self.predictor.config)]
        meta["optional_keys"] = [streams.STEP_KEY, streams.EPISODE_KEY]
        return meta

    def observation_keys(self):
        """The checkpoint's inputs, and the step and episode keys that tell its streams apart."""
        keys = self.model.bc_model.observation_keys(self.predictor.config)
        return keys + [streams.STEP_KEY, streams.EPISODE_KEY]

    def reset(self):
        self.streams.clear()

    def _new_episode(self, obs, stream, tcp):
        if "frame" not in stream:
            return True
        by_step = streams.new_episode_by_step(obs, stream)
        if by_step is not None:
            return by_step
        if self.start_tcp is not None and \
                np.linalg.norm(tcp - self.start_tcp) <= self.start_tolerance:
            return True
        return bool(np.linalg.norm(tcp - stream["tcp"]) > self.DP_MAX_TRAVEL_M)

    def infer_batch(self, obs_list):
        """One batched sampler call for a list of observations (each its own stream), or one
        call per entry with --batch-invariant (each answer then the unbatched one, bit for bit)."""
        if self.batch_invariant and len(obs_list) > 1:
            return [self._infer(obs_list[i:i + 1], i)[0] for i in range(len(obs_list))]
        return self._infer(obs_list)

    def _infer(self, obs_list, first_position=0):
        return self.timed(lambda: self._sample(obs_list, first_position), len(obs_list))

    def _sample(self, obs_list, first_position):
        prev, cur, queries = [], [], []
        for position, obs in enumerate(obs_list, start=first_position):
            frame = self.predictor.frame(obs)
            tcp = np.asarray(obs[self.model.bc_model.STATE_KEY], np.float64).reshape(-1)[:3]
            stream = self.streams.stream(obs, position)
            if self._new_episode(obs, stream, tcp):
                stream.clear()
                stream.update(frame=frame, queries=0)
                self.new_episodes += 1
            prev.append(stream["frame"])
            cur.append(frame)
            queries.append(stream["queries"])
            stream.update(frame=frame, tcp=tcp, queries=stream["queries"] + 1)
            if streams.step_of(obs) is not None:
                stream["step"] = streams.step_of(obs)
        actions = self.predictor.predict(prev, cur, queries)[:, :self.chunk]
        return [{"actions": a} for a in actions]

    def infer(self, obs):
        return self.infer_batch([obs])[0]

    def extra_stats(self):
        return {"episodes_seen": self.new_episodes}

    def extra_line(self, stats):
        return f"{stats['episodes_seen']} episodes, "
