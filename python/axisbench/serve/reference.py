"""The reference policies, which need no checkpoint: zero (no motion), noise (seeded random
displacements) and oracle (reaches an object from the privileged keys)."""

import numpy as np

from axisbench.serve.policy import BasePolicy


class ZeroPolicy(BasePolicy):
    """Always the zero action: no motion, gripper at 0."""

    name = "zero"

    def infer(self, obs):
        return {"actions": np.zeros(self.action_shape(), dtype=np.float32)}


class NoisePolicy(BasePolicy):
    """Gaussian displacements (stddev --scale, metres and radians), gripper uniform in
    [-1, 1]; the sequence depends on --seed only."""

    name = "noise"

    def __init__(self, args):
        super().__init__(args)
        self.seed = args.seed
        self.scale = args.scale
        self.rng = np.random.default_rng(self.seed)

    def infer(self, obs):
        a = self.rng.normal(0.0, self.scale, self.action_shape())
        a[..., -1] = self.rng.uniform(-1.0, 1.0, a[..., -1].shape)
        return {"actions": a.astype(np.float32)}

    def reset(self):
        self.rng = np.random.default_rng(self.seed)


class OraclePolicy(BasePolicy):
    """Reaches the object named --target from the privileged keys that `axisbench eval
    --privileged` adds ("privileged/<target>_pos"), with the TCP position from
    "observation/state": above it, down to its centre + --grasp-dz, close, lift by --lift.
    Stateless (each reply follows from the observation), so it needs no reset."""

    name = "oracle"
    approach = 0.10      # m above the grasp point before descending
    max_step = 0.02      # m per action
    xy_tolerance = 0.004
    z_tolerance = 0.004
    closed_below = 0.098  # m finger opening: the gripper has closed on something

    def __init__(self, args):
        super().__init__(args)
        self.target = args.target
        self.grasp_dz = args.grasp_dz
        self.lift = args.lift

    def infer(self, obs):
        key = f"privileged/{self.target}_pos"
        if key not in obs:
            raise KeyError(f"oracle needs {key}: run axisbench eval with --privileged")
        state = np.asarray(obs["observation/state"], dtype=np.float64)
        tcp, opening = state[:3], state[6] + state[7]
        grasp = np.asarray(obs[key], dtype=np.float64) + [0.0, 0.0, self.grasp_dz]
        above = grasp + [0.0, 0.0, self.approach]
        gripper = -1.0
        xy_error = np.linalg.norm(tcp[:2] - grasp[:2])
        if opening < self.closed_below and tcp[2] < grasp[2] + self.approach:
            goal, gripper = grasp + [0.0, 0.0, self.lift], 1.0  # holding: lift
        elif xy_error > self.xy_tolerance:
            # Travel at the approach height; rise first if below it.
            goal = above if tcp[2] >= above[2] - 0.02 else np.array([tcp[0], tcp[1], above[2]])
        elif abs(tcp[2] - grasp[2]) > self.z_tolerance:
            goal = grasp
        else:
            goal, gripper = grasp, 1.0
        delta = goal - tcp
        norm = np.linalg.norm(delta)
        if norm > self.max_step:
            delta *= self.max_step / norm
        action = np.zeros(self.action_dim, dtype=np.float32)
        action[:3] = delta
        action[-1] = gripper
        shape = self.action_shape()
        return {"actions": np.broadcast_to(action, shape).astype(np.float32)}

