"""Episode streams: the per-episode state of a served policy that remembers (DP's previous
frame, BC's temporal ensemble), over a protocol that sends no reset."""

import asyncio
import weakref

import numpy as np

STEP_KEY = "observation/step"
EPISODE_KEY = "observation/episode"


def step_of(obs):
    """The observation's control step (the optional integer key "observation/step"), or None."""
    if STEP_KEY not in obs:
        return None
    return int(np.asarray(obs[STEP_KEY]).reshape(-1)[0])


class EpisodeStreams:
    """Which episode an observation belongs to. A stream is one episode: per value of the
    optional integer key "observation/episode" where the client sends one (the harness does),
    else per connection and position in a batched request. stream(obs, position) is that
    episode's state, a dict the policy fills (empty when the stream is new); the policy decides
    when a stream starts a new episode (new_episode_by_step: "observation/step" 0, or not after
    the stream's last)."""

    MAX_STREAMS = 4096  # streams keyed by "observation/episode" kept, the oldest dropped

    def __init__(self):
        self.by_connection = weakref.WeakKeyDictionary()  # asyncio task -> {position: stream}
        self.by_episode = {}
        self.local = {}

    def clear(self):
        self.by_connection.clear()
        self.by_episode.clear()
        self.local.clear()

    def stream(self, obs, position) -> dict:
        if EPISODE_KEY in obs:
            key = int(np.asarray(obs[EPISODE_KEY]).reshape(-1)[0])
            if key not in self.by_episode and len(self.by_episode) >= self.MAX_STREAMS:
                self.by_episode.pop(next(iter(self.by_episode)))
            return self.by_episode.setdefault(key, {})
        try:
            task = asyncio.current_task()  # the connection's handler
        except RuntimeError:  # called outside an event loop (tools, tests)
            task = None
        streams = self.local if task is None else self.by_connection.setdefault(task, {})
        return streams.setdefault(position, {})


def new_episode_by_step(obs, stream):
    """Whether `obs` starts a new episode of `stream` by its step key: True when the key is 0
    or not after the stream's last step, False when it follows, None without the key."""
    step = step_of(obs)
    if step is None:
        return None
    return step == 0 or step <= stream.get("step", -1)
