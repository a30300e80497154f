"""axisbench as an environment with gymnasium's interface: axisbench.make(task, ...) steps the
evaluator's own closed loop (C++ rollout::Episode, through axisbench._native) one action at a
time, so an episode run from Python executes, observes and ends as `axisbench eval` and
`axisbench demo` run it. Observations carry the socket protocol's keys (DESIGN.md, "Observation
sent to a policy"); obs_format="lerobot" gives LeRobot's names (`pixels` per camera,
`agent_pos`). Works without gymnasium: the spaces are then plain descriptions.

    env = axisbench.make("pick_up_bowl", cues=["axis_cue"], image_size=(128, 128))
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(np.zeros(7, np.float32))

reset(seed, options): with a seed, episode `options["index"]` (default 0) starts where
`axisbench demo --seed SEED` places its episode of that index; without, the next index of the
last seed. options may instead hold "episode" (a suite manifest line, dict or JSON text),
"placement" ({"objects": [{"name", "xy", "yaw"}], "articulated": [...]}),
"azimuth_offset_deg" and "calibration" ({"rotation_deg", "translation_cm", "focal_pct",
"principal_px"}: the cues' calibration error drawn from the episode's seed, as a sweep's
perturbation level)."""

import functools
import json
import os
import re
import string

import numpy as np

from axisbench import native

ACTION_DIM = 7
# What the action space declares (and samples from): the harness executes any finite action;
# these bounds hold what a control step at 10 Hz can reach (m, rad) and the gripper's range.
ACTION_LOW = np.array([-0.05] * 3 + [-0.5] * 3 + [-1.0], dtype=np.float32)
ACTION_HIGH = -ACTION_LOW
OBS_FORMATS = ("wire", "lerobot")
VIEWS = ("front", "wrist")
PREFIX = "observation/"


def _gymnasium():
    try:
        import gymnasium
        return gymnasium
    except ImportError:
        return None


def task_id(task_name):
    """The registered id of a task: pick_up_bowl -> axisbench/PickUpBowl-v0."""
    return "axisbench/" + "".join(w.capitalize() for w in task_name.split("_")) + "-v0"


def task_of_id(name):
    """The task an id names (axisbench/PickUpBowl-v0 -> pick_up_bowl); other names unchanged."""
    m = re.fullmatch(r"(?:axisbench/)?([A-Z][A-Za-z0-9]*)(?:-v0)?", name)
    if not m:
        return name
    return re.sub(r"(?<!^)(?=[A-Z])", "_", m.group(1)).lower()


def _cue_entries(cues):
    if cues is None:
        return None
    if isinstance(cues, (str, dict)):
        cues = [cues]
    out = []
    for c in cues:
        if not isinstance(c, (str, dict)):
            raise TypeError(f"cues: each entry is a cue name or a cue object (dict), got {c!r}")
        out.append(json.dumps(c))
    return out


def _native_kwargs(task, views, cues, image_size, privileged, cameras, observation_keys,
                   max_episode_steps, stop_at_success):
    views = (views,) if isinstance(views, str) else tuple(views)
    for v in views:
        if v not in VIEWS:
            raise ValueError(f"views: unknown view {v!r}; the views are {', '.join(VIEWS)}")
    if not views:
        raise ValueError("views: at least one of front, wrist")
    width = height = 0
    if image_size is not None:
        if isinstance(image_size, int):
            image_size = (image_size, image_size)
        if len(image_size) != 2:
            raise ValueError(f"image_size: (height, width) or one int, got {image_size!r}")
        height, width = (int(x) for x in image_size)
        if width <= 0 or height <= 0:
            raise ValueError(f"image_size: must be positive, got {image_size!r}")
    if max_episode_steps is not None and int(max_episode_steps) < 1:
        raise ValueError(f"max_episode_steps: must be positive, got {max_episode_steps!r}")
    return dict(task=str(task), front="front" in views, wrist="wrist" in views,
                cues=_cue_entries(cues), width=width, height=height,
                privileged=bool(privileged), cameras=bool(cameras),
                observation_keys=None if observation_keys is None else list(observation_keys),
                max_steps=-1 if max_episode_steps is None else int(max_episode_steps),
                stop_at_success=bool(stop_at_success))


def _reset_options(options):
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"reset: options must be a dict, got {type(options).__name__}")
    options = dict(options)
    if isinstance(options.get("episode"), str):
        try:
            options["episode"] = json.loads(options["episode"])
        except json.JSONDecodeError as e:
            raise ValueError(f"reset options: episode: not a JSON manifest line: {e}") from None
    return options


def _check_seed(seed):
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"reset: seed must be an int in [0, 2**64), got {seed!r}")
    return int(seed)


def to_lerobot(obs):
    """A wire observation in LeRobot's names: pixels {image, wrist_image, image_<cue>, ...}
    (every uint8 H x W x 3 entry, its key without "observation/"), agent_pos (the state), the
    other entries under their wire keys."""
    out = {"pixels": {}}
    for k, v in obs.items():
        if k == PREFIX + "state":
            out["agent_pos"] = v
        elif isinstance(v, np.ndarray) and v.dtype == np.uint8 and v.ndim == 3:
            out["pixels"][k[len(PREFIX):] if k.startswith(PREFIX) else k] = v
        else:
            out[k] = v
    return out


def _space_of(value, gym):
    if isinstance(value, dict):
        items = {k: _space_of(v, gym) for k, v in value.items()}
        return gym.spaces.Dict(items) if gym else items
    if isinstance(value, str):
        return (gym.spaces.Text(max_length=4096, charset=string.printable) if gym
                else {"type": "str"})
    a = np.asarray(value)
    if gym is None:
        return {"shape": tuple(a.shape), "dtype": str(a.dtype)}
    if a.dtype == np.uint8:
        return gym.spaces.Box(0, 255, a.shape, np.uint8)
    if np.issubdtype(a.dtype, np.integer):
        return gym.spaces.Box(0, np.iinfo(np.int64).max, a.shape, np.int64)
    return gym.spaces.Box(-np.inf, np.inf, a.shape, a.dtype)


class AxisbenchEnv:
    """One axisbench task as a gymnasium-shaped environment (a gymnasium.Env subclass when
    gymnasium imports). See the module's docstring; `make` builds it."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, task, *, views=VIEWS, cues=None, image_size=None, obs_format="wire",
                 privileged=False, cameras=True, observation_keys=None, max_episode_steps=None,
                 stop_at_success=True, render_mode="rgb_array"):
        if obs_format not in OBS_FORMATS:
            raise ValueError(f"obs_format: {obs_format!r} is not one of {', '.join(OBS_FORMATS)}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: only 'rgb_array', got {render_mode!r}")
        self._native = native.load().Env(**_native_kwargs(
            task_of_id(task), views, cues, image_size, privileged, cameras, observation_keys,
            max_episode_steps, stop_at_success))
        self.obs_format = obs_format
        self.render_mode = render_mode
        self.task = self._native.task_name
        self.task_description = self._native.instruction
        self._max_episode_steps = self._native.max_steps
        self.stage_names = list(self._native.stage_names)
        self.metadata = {**self.metadata, "render_fps": self._native.control_hz}
        self._seed = None
        self._next_index = 0
        self._done = True
        self._closed = False
        # The spaces, from one observation of the default placement (shapes depend on the
        # options only).
        gym = _gymnasium()
        first = self._format(self._native.reset(0, "{}"))
        self.observation_space = _space_of(first, gym)
        self.action_space = (gym.spaces.Box(ACTION_LOW, ACTION_HIGH, (ACTION_DIM,), np.float32)
                             if gym else {"shape": (ACTION_DIM,), "dtype": "float32",
                                          "low": ACTION_LOW.tolist(), "high": ACTION_HIGH.tolist()})
        self._reset_called = False

    # gymnasium's interface -------------------------------------------------------------

    def reset(self, *, seed=None, options=None):
        self._check_open()
        options = _reset_options(options)
        if seed is not None:
            self._seed = _check_seed(seed)
            self._next_index = 0
        elif self._seed is None:
            self._seed = int.from_bytes(os.urandom(8), "little")
        if "index" in options:
            index = options["index"]
            if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or index < 0:
                raise ValueError(f"reset options: index must be an int >= 0, got {index!r}")
            self._next_index = int(index)
        if "episode" not in options:
            options["index"] = self._next_index
            self._next_index += 1
        obs = self._native.reset(self._seed, json.dumps(options))
        self._done = False
        self._reset_called = True
        return self._format(obs), self._info()

    def step(self, action):
        self._check_open()
        if not self._reset_called:
            raise RuntimeError("step: call reset() first")
        if self._done:
            raise RuntimeError("step: the episode has ended (terminated or truncated); call "
                               "reset() to start another")
        obs, reward, terminated, truncated = self._native.step(action)
        self._done = terminated or truncated
        return self._format(obs), float(reward), bool(terminated), bool(truncated), self._info()

    def render(self):
        self._check_open()
        return self._native.render_front()

    def close(self):
        if not self._closed:
            self._closed = True
            self._native = None

    # axisbench's additions ----------------------------------------------------------------

    def state(self):
        """The simulator's full state (float64), as a demonstration's `states` row holds it."""
        self._check_open()
        return self._native.state()

    def episode_record(self):
        """The current episode's outcome as episodes.jsonl writes it (success, success_at_end,
        steps, actions_hash, stages, ...); final once the episode has ended."""
        self._check_open()
        return self._native.stats()

    def cue_inputs(self, view="front"):
        """What the current observation's cues of `view` were computed from: K, T_cw (the cue's
        camera, calibration error applied), tcp_pose (4x4, base frame), gripper (0 closed .. 1
        open), rgb, depth (or None), history (TCP positions, oldest first), width, height:
        the arguments of axisbench.cue.render."""
        self._check_open()
        return self._native.cue_inputs(view)

    @property
    def observation_keys(self):
        return list(self._native.observation_keys)

    @property
    def unwrapped(self):
        return self

    # ------------------------------------------------------------------------------------

    def _check_open(self):
        if self._closed:
            raise RuntimeError("the environment is closed")

    def _format(self, obs):
        return to_lerobot(obs) if self.obs_format == "lerobot" else obs

    def _info(self):
        s = self._native.stats()
        furthest = s["furthest_stage"]
        info = {"is_success": bool(s["success"]), "steps": s["steps"],
                "stage": self.stage_names[furthest] if furthest >= 0 else None,
                "furthest_stage": furthest,
                "stages_reached": {n: k <= furthest for k, n in enumerate(self.stage_names)},
                "task": self.task}
        if self._native.ended:
            info["episode"] = s
        return info

    def __repr__(self):
        return f"<AxisbenchEnv {self.task}>"


@functools.lru_cache(maxsize=None)
def _subclass_gymnasium():
    """AxisbenchEnv as a gymnasium.Env where gymnasium imports (check_env and wrappers want
    one); the class itself otherwise."""
    gym = _gymnasium()
    if gym is None:
        return AxisbenchEnv
    return type("AxisbenchEnv", (AxisbenchEnv, gym.Env), {"__module__": __name__})


def make(task, **options):
    """The environment of `task` (a name under tasks/, a task file, or a registered id such
    as axisbench/PickUpBowl-v0). Options: views ("front", "wrist"), cues (names or cue objects:
    the task's cues and the presets, axisbench.cue.names()), image_size ((h, w) or an int),
    obs_format ("wire" | "lerobot"), privileged (privileged/<object>_pos and _quat keys),
    cameras (intrinsics/extrinsics keys), observation_keys (only these), max_episode_steps,
    stop_at_success, render_mode. An unknown task, cue, key or option raises ValueError or
    TypeError naming it."""
    return _subclass_gymnasium()(task, **options)


class AxisbenchVectorEnv:
    """N environments of one task stepped in one call on C++ threads (gymnasium's vector API:
    batched observations, arrays of rewards and flags, NEXT_STEP autoreset: the step after an
    episode ended resets it, its action ignored, and says so in info["autoreset"]). After
    reset(seed), environment i's k-th episode is episode i + k N of `axisbench demo --seed
    SEED`'s placements, whatever the thread count."""

    def __init__(self, task, num_envs, *, threads=1, views=VIEWS, cues=None, image_size=None,
                 obs_format="wire", privileged=False, cameras=True, observation_keys=None,
                 max_episode_steps=None, stop_at_success=True):
        if obs_format not in OBS_FORMATS:
            raise ValueError(f"obs_format: {obs_format!r} is not one of {', '.join(OBS_FORMATS)}")
        self._native = native.load().VectorEnv(num_envs=int(num_envs), threads=int(threads),
                                               **_native_kwargs(
            task_of_id(task), views, cues, image_size, privileged, cameras, observation_keys,
            max_episode_steps, stop_at_success))
        self.num_envs = int(num_envs)
        self.obs_format = obs_format
        first = self._native.env(0)
        self.task_description = first.instruction
        self._max_episode_steps = first.max_steps
        self.stage_names = list(first.stage_names)
        self.action_space = {"shape": (self.num_envs, ACTION_DIM), "dtype": "float32"}
        self._seed = None

    def reset(self, *, seed=None, options=None):
        if seed is None:
            seed = self._seed if self._seed is not None else int.from_bytes(os.urandom(8), "little")
        self._seed = _check_seed(seed)
        obs = self._native.reset(self._seed, json.dumps(_reset_options(options)))
        return self._stack(obs), self._infos([False] * self.num_envs)

    def step(self, actions):
        out = self._native.step(actions)
        obs = self._stack([o[0] for o in out])
        rewards = np.array([o[1] for o in out], dtype=np.float64)
        terminated = np.array([o[2] for o in out], dtype=bool)
        truncated = np.array([o[3] for o in out], dtype=bool)
        return obs, rewards, terminated, truncated, self._infos([o[4] for o in out])

    def close(self):
        self._native = None

    def _stack(self, obs):
        if self.obs_format == "lerobot":
            obs = [to_lerobot(o) for o in obs]
        return _stack_dicts(obs)

    def _infos(self, autoreset):
        stats = [self._native.env(i).stats() for i in range(self.num_envs)]
        return {"is_success": np.array([s["success"] for s in stats]),
                "steps": np.array([s["steps"] for s in stats]),
                "furthest_stage": np.array([s["furthest_stage"] for s in stats]),
                "autoreset": np.array(autoreset, dtype=bool)}


def _stack_dicts(items):
    first = items[0]
    if isinstance(first, dict):
        return {k: _stack_dicts([it[k] for it in items]) for k in first}
    if isinstance(first, str):
        return list(items)
    return np.stack([np.asarray(it) for it in items])


def make_vec(task, num_envs, threads=1, **options):
    """AxisbenchVectorEnv(task, num_envs, threads=threads, **options)."""
    return AxisbenchVectorEnv(task, num_envs, threads=threads, **options)


def make_env(n_envs=1, use_async_envs=False, task="pick_up_bowl", **options):
    """LeRobot EnvHub's contract: a gymnasium vector env of `n_envs` copies of `task`
    (AsyncVectorEnv with use_async_envs, else SyncVectorEnv), LeRobot's observation names.
    Needs gymnasium; without it, raises ImportError (AxisbenchVectorEnv needs none)."""
    gym = _gymnasium()
    if gym is None:
        raise ImportError("make_env returns a gymnasium vector env: install gymnasium, or use "
                          "axisbench.make_vec (no gymnasium needed)")
    options.setdefault("obs_format", "lerobot")
    fns = [lambda: make(task, **options) for _ in range(int(n_envs))]
    return gym.vector.AsyncVectorEnv(fns) if use_async_envs else gym.vector.SyncVectorEnv(fns)


def register_envs(tasks=None):
    """Registers axisbench/<Task>-v0 for every task under tasks/ (or those named) with
    gymnasium, if it imports; returns the ids (empty without gymnasium)."""
    gym = _gymnasium()
    if gym is None:
        return []
    from axisbench.paths import ROOT
    names = tasks or sorted(p.stem for p in (ROOT / "tasks").glob("*.json"))
    ids = []
    for name in names:
        tid = task_id(name)
        if tid not in gym.registry:
            gym.register(id=tid, entry_point="axisbench.env:make", kwargs={"task": name})
        ids.append(tid)
    return ids
