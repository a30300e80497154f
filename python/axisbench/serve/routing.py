"""One learned policy per task behind one server (--route TASK=CHECKPOINT), chosen by the
observation's prompt."""

import argparse
import json

from axisbench import paths
from axisbench.serve.policy import BasePolicy


class RoutedPolicy(BasePolicy):
    """One learned policy per task behind one server, for a suite whose tasks share it
    (`axisbench suite run`): --route TASK=CHECKPOINT, once per task, serves `kind` (--policy's
    class) with each checkpoint, and each observation goes to the one whose task's instruction
    (tasks/TASK.json) is its "prompt". A prompt that no route names fails the request, naming
    it and the routes. A batch is split by prompt and answered in its order."""

    def __init__(self, args, kind):
        super().__init__(args)
        self.name = f"{kind.name} routed by prompt"
        self.routes = {}  # instruction -> (task, policy)
        for item in args.route:
            task, sep, checkpoint = item.partition("=")
            task_file = paths.ROOT / "tasks" / f"{task}.json"
            if not sep or not checkpoint:
                raise SystemExit(f"serve_policy: --route {item!r}: expected TASK=CHECKPOINT")
            if not task_file.is_file():
                raise SystemExit(f"serve_policy: --route {item!r}: no task file {task_file}")
            instruction = json.loads(task_file.read_text())["instruction"]
            if instruction in self.routes:
                raise SystemExit(f"serve_policy: --route {item!r}: the prompt {instruction!r} "
                                 f"is routed already (to {self.routes[instruction][0]})")
            self.routes[instruction] = (task, kind(argparse.Namespace(
                **{**vars(args), "checkpoint": checkpoint})))
        first = next(iter(self.routes.values()))[1]
        self.action_dim, self.chunk = first.action_dim, first.chunk

    def metadata(self):
        """With each route's metadata, and the union of the keys the routes read, the prompt
        included ("observation_keys"; left out where a route does not say)."""
        meta = super().metadata()
        meta["routes"] = {task: p.metadata() for task, p in self.routes.values()}
        keys = ["prompt"]
        for route in meta["routes"].values():
            if "observation_keys" not in route:
                return meta
            keys += [k for k in route["observation_keys"] if k not in keys]
        meta["observation_keys"] = keys
        return meta

    def policy_of(self, obs):
        prompt = obs.get("prompt")
        if prompt not in self.routes:
            known = ", ".join(f"{p!r} ({t})" for p, (t, _) in self.routes.items())
            raise ValueError(f"no --route for the prompt {prompt!r} (routed: {known})")
        return self.routes[prompt][1]

    def infer(self, obs):
        return self.policy_of(obs).infer(obs)

    def infer_batch(self, observations):
        groups = {}
        for i, obs in enumerate(observations):
            groups.setdefault(id(self.policy_of(obs)), (self.policy_of(obs), []))[1].append(i)
        replies = [None] * len(observations)
        for policy, indices in groups.values():
            for i, reply in zip(indices, policy.infer_batch([observations[i] for i in indices])):
                replies[i] = reply
        return replies

    def reset(self):
        for _, p in self.routes.values():
            p.reset()

    def close(self):
        for _, p in self.routes.values():
            p.close()

    def stats(self):
        return {**super().stats(), "routes": {t: p.stats() for t, p in self.routes.values()}}
