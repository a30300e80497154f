#!/usr/bin/python3
"""axisbench from Python (issue 33): axisbench.make's environment against the command's own
records. A demonstration `axisbench demo` recorded, replayed action by action through the
environment, passes through every recorded state bit for bit and succeeds at the recorded step;
observations carry the wire keys; the cue axisbench.cue.render draws from the observation's
camera and TCP pose equals the observation's cue byte for byte, for every cue type; bad input
raises an exception naming the problem; a fixed-size fuzz of step/reset arguments never crashes
the interpreter; the vector environment's episodes are the single environment's."""

import json
import pathlib
import subprocess

import numpy as np
import pytest
from conftest import BINARY, ROOT, require  # noqa: E402

from axisbench import paths

TASK = "pick_up_bowl"
SMALL = 48  # pixels: image size where the pixels themselves are not under test
DEMO_SEED = 5

native_built = any(paths.NATIVE_DIR.glob("_native*.so"))
pytestmark = pytest.mark.skipif(not (native_built and pathlib.Path(BINARY).exists()),
                                reason="the axisbench binary or Python module is not built")


def gymnasium_or_skip():
    try:
        import gymnasium
        return gymnasium
    except ImportError:
        pytest.skip("gymnasium is not installed (Debian 12 has no package for it): its "
                    "check_env and registry are not exercised here")


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """One recorded demonstration of the task (the expert's, seed DEMO_SEED)."""
    import h5py
    out = tmp_path_factory.mktemp("demo") / "demo.hdf5"
    p = subprocess.run([BINARY, "demo", "--task", ROOT / f"tasks/{TASK}.json", "--episodes", "1",
                        "--seed", str(DEMO_SEED), "--out", out, "--quiet"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    with h5py.File(out, "r") as f:
        d = f["data/demo_0"]
        yield {"actions": d["actions"][()], "states": d["states"][()],
               "success": bool(d.attrs["success"]), "obs": {k: d["obs"][k][()] for k in d["obs"]}}


@pytest.fixture(scope="module")
def env():
    import axisbench
    e = axisbench.make(TASK, views=("front",), image_size=SMALL)
    yield e
    e.close()


def test_a_recorded_demonstration_replays_bit_for_bit_and_succeeds_at_its_step(env, demo):
    actions, states = demo["actions"], demo["states"]
    assert demo["success"]
    obs, info = env.reset(seed=DEMO_SEED, options={"index": 0})
    assert not info["is_success"]
    for t, a in enumerate(actions):
        assert np.array_equal(env.state(), states[t]), f"state before action {t} differs"
        obs, reward, terminated, truncated, info = env.step(a)
        last = t == len(actions) - 1
        assert terminated == last and not truncated, t
        assert info["is_success"] == last and reward == (1.0 if last else 0.0)
    assert info["episode"]["success"] and info["episode"]["steps"] == len(actions)
    assert info["stage"] == env.stage_names[-1]
    assert all(info["stages_reached"].values())
    # The recorded proprioception of the last step is the observation's before it.
    with pytest.raises(RuntimeError, match="episode has ended"):
        env.step(np.zeros(7))


def test_observations_carry_the_wire_keys_and_the_prompt(demo):
    import axisbench
    e = axisbench.make(TASK, image_size=SMALL, privileged=True)
    obs, info = e.reset(seed=DEMO_SEED)
    assert obs["prompt"] == e.task_description
    assert obs["observation/image"].shape == (SMALL, SMALL, 3)
    assert obs["observation/image"].dtype == np.uint8
    assert obs["observation/wrist_image_axis_cue"].shape == (SMALL, SMALL, 3)
    assert obs["observation/state"].dtype == np.float32 and obs["observation/state"].shape == (8,)
    assert obs["observation/step"] == 0
    assert "privileged/bowl_pos" in obs
    assert list(obs) == sorted(obs)  # a msgpack map's order: by key
    assert set(obs) == set(e.observation_keys)
    # The demo's first proprioception is the first observation's (float64 there, float32 here).
    state = np.concatenate([demo["obs"]["ee_pos"][0], demo["obs"]["ee_ori"][0],
                            demo["obs"]["gripper_states"][0]]).astype(np.float32)
    assert np.array_equal(obs["observation/state"], state)
    lerobot = axisbench.make(TASK, image_size=SMALL, obs_format="lerobot")
    lobs, _ = lerobot.reset(seed=DEMO_SEED)
    assert set(lobs["pixels"]) == {"image", "wrist_image", "image_axis_cue", "wrist_image_axis_cue"}
    assert np.array_equal(lobs["agent_pos"], obs["observation/state"])
    assert np.array_equal(lobs["pixels"]["image"], obs["observation/image"])
    space = lerobot.observation_space
    shape = space["pixels"]["image"] if isinstance(space, dict) else space["pixels"]["image"].shape
    assert (shape["shape"] if isinstance(shape, dict) else shape) == (SMALL, SMALL, 3)
    assert lerobot._max_episode_steps == e._max_episode_steps > 0
    assert e.render().shape == (SMALL, SMALL, 3)


# One cue of each type of the cue table, and the presets' variants of the axis type.
CUES = ["axis_cue", "axis_overlay", "axis_center", "axis_raw", "reticle", "trace", "plucker",
        "plucker_64"]


def test_the_python_cue_equals_the_observations_cue_byte_for_byte_for_every_cue_type():
    import axisbench
    from axisbench import cue
    assert set(CUES) == set(cue.names())
    e = axisbench.make(TASK, image_size=SMALL, cues=CUES)
    obs, _ = e.reset(seed=DEMO_SEED, options={"calibration": {"rotation_deg": 3,
                                                              "translation_cm": 2}})
    rng = np.random.default_rng(0)
    for _ in range(3):  # a few steps in: the trace has a history, the TCP has moved
        obs, *_ = e.step(np.r_[rng.normal(0, 0.01, 6), 1.0])
    for view, prefix in [("front", "observation/image"), ("wrist", "observation/wrist_image")]:
        inputs = e.cue_inputs(view)
        for name in CUES:
            got = cue.render(name, inputs["K"], inputs["T_cw"], inputs["tcp_pose"],
                             inputs["width"], inputs["height"], gripper=inputs["gripper"],
                             depth=inputs["depth"], rgb=inputs["rgb"],
                             history=inputs["history"])
            want = obs[f"{prefix}_{name}"]
            assert got.dtype == want.dtype and got.shape == want.shape, (view, name)
            assert np.array_equal(got, want), f"{view} {name}: {np.sum(got != want)} values differ"


def test_the_tcp_pose_of_the_joint_positions_is_the_simulators():
    import axisbench
    from axisbench import robot
    e = axisbench.make(TASK, views=("front",), image_size=SMALL)
    obs, _ = e.reset(seed=1)
    obs, *_ = e.step(np.array([0.01, -0.01, 0.02, 0.0, 0.05, 0.0, 1.0]))
    X = robot.tcp_pose(obs["observation/joint_position"].astype(np.float64))
    inputs = e.cue_inputs("front")
    # joint positions travel as float32: 1e-7 rad of rounding moves the TCP by under 1e-6 m
    assert np.allclose(X, inputs["tcp_pose"], atol=1e-5)
    with pytest.raises(ValueError, match="6 joint positions"):
        robot.tcp_pose([0.0] * 5)


BAD_MAKE = [
    (dict(task="no_such_task"), ValueError, "no_such_task"),
    (dict(task=TASK, cues=["no_such_cue"]), ValueError, "no_such_cue"),
    (dict(task=TASK, observation_keys=["observation/nope"]), ValueError, "observation/nope"),
    (dict(task=TASK, views=("left",)), ValueError, "left"),
    (dict(task=TASK, obs_format="rlds"), ValueError, "rlds"),
    (dict(task=TASK, image_size=(0, 10)), ValueError, "image_size"),
    (dict(task=TASK, no_such_option=1), TypeError, "no_such_option"),
]


@pytest.mark.parametrize("kwargs,error,needle", BAD_MAKE)
def test_bad_options_raise_an_exception_naming_them(kwargs, error, needle):
    import axisbench
    with pytest.raises(error, match=needle):
        axisbench.make(**kwargs)


def test_bad_actions_and_reset_options_raise_exceptions_naming_them(env):
    with pytest.raises(RuntimeError, match="reset"):
        type(env)(TASK, views=("front",), image_size=SMALL).step(np.zeros(7))
    env.reset(seed=0)
    for action, needle in [(np.zeros(6), r"shape \(7,\)"), (np.zeros((2, 7)), r"shape \(7,\)"),
                           ([0, 0, float("nan"), 0, 0, 0, 0], "NaN"),
                           ([0, 0, 0, float("inf"), 0, 0, 0], "infinite"),
                           ("seven", "expected 7 numbers"), (None, "expected 7 numbers")]:
        with pytest.raises(ValueError, match=needle):
            env.step(action)
    env.step(np.zeros(7))  # the episode goes on after refused actions
    for options, needle in [({"bogus": 1}, "bogus"), ({"index": -1}, "index"),
                            ({"placement": {"objects": [{"name": "cup", "xy": [0.5, 0]}]}}, "cup"),
                            ({"calibration": {"rotation": 3}}, "rotation"),
                            ({"episode": "{not json"}, "JSON")]:
        with pytest.raises(ValueError, match=needle):
            env.reset(seed=0, options=options)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)


def test_a_suite_manifest_line_starts_the_episode_it_describes():
    import axisbench
    lines = (ROOT / "suites/axisbench_v1.episodes.jsonl").read_text().splitlines()
    line = next(json.loads(l) for l in lines if json.loads(l)["task"] == TASK)
    e = axisbench.make(TASK, views=("front",), image_size=SMALL, privileged=True)
    obs, _ = e.reset(options={"episode": line})
    want = [o for o in line["objects"] if o["name"] == "bowl"][0]["xy"]
    assert np.allclose(obs["privileged/bowl_pos"][:2], want, atol=0.005)  # m: it settles
    assert e._native.max_steps == e._max_episode_steps
    other = next(json.loads(l) for l in lines if json.loads(l)["task"] != TASK)
    with pytest.raises(ValueError, match="is of task"):
        e.reset(options={"episode": other})


def test_the_vector_envs_episodes_are_the_single_envs():
    import axisbench
    n = 3
    vec = axisbench.make_vec(TASK, n, threads=2, views=("front",), image_size=SMALL)
    single = axisbench.make(TASK, views=("front",), image_size=SMALL)
    obs, _ = vec.reset(seed=DEMO_SEED)
    assert obs["observation/image"].shape == (n, SMALL, SMALL, 3)
    rng = np.random.default_rng(1)
    actions = [np.c_[rng.normal(0, 0.01, (n, 6)), np.ones(n)] for _ in range(4)]
    for a in actions:
        obs, rewards, terminated, truncated, info = vec.step(a)
    for i in range(n):
        sobs, _ = single.reset(seed=DEMO_SEED, options={"index": i})
        for a in actions:
            sobs, *_ = single.step(a[i])
        assert np.array_equal(single.state(), vec._native.env(i).state()), i
        assert np.array_equal(sobs["observation/image"], obs["observation/image"][i]), i
    with pytest.raises(ValueError, match=r"\(3, 7\)"):
        vec.step(np.zeros((2, 7)))


def test_step_releases_the_gil():
    """Another Python thread runs during env.step: with a switch interval far longer than the
    test, a waiting thread gets the interpreter only where the running one releases it."""
    import sys
    import threading
    import axisbench
    e = axisbench.make(TASK, views=("front",), image_size=SMALL)
    e.reset(seed=0)
    go, ran = threading.Event(), []
    t = threading.Thread(target=lambda: (go.wait(), ran.append(1)))
    t.start()
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)  # s: no forced switch while this test runs
    try:
        go.set()       # the thread now waits for the interpreter lock alone
        e.step(np.zeros(7))
        got = list(ran)  # read before anything else could release the lock
    finally:
        sys.setswitchinterval(interval)
    t.join()
    assert got == [1]


def test_a_fuzz_of_step_and_reset_arguments_raises_only_python_exceptions():
    """A fixed number of random calls (scripts/fuzz_python_env.py runs it for longer)."""
    from axisbench import env_fuzz
    counts = env_fuzz.fuzz(iterations=60, seed=0, image_size=SMALL)
    assert counts["calls"] == 60 and counts["crashes"] == 0
    assert counts["refused"] > 0 and counts["accepted"] > 0


def test_without_gymnasium_the_spaces_are_plain_descriptions_and_make_env_says_why(env):
    try:
        import gymnasium  # noqa: F401
        pytest.skip("gymnasium is installed: test_gymnasium_check_env_passes covers it")
    except ImportError:
        pass
    import axisbench
    assert env.observation_space["observation/image"] == {"shape": (SMALL, SMALL, 3),
                                                          "dtype": "uint8"}
    assert env.action_space["shape"] == (7,)
    assert axisbench.register_envs() == []
    with pytest.raises(ImportError, match="gymnasium"):
        axisbench.make_env(n_envs=2)


def test_gymnasium_check_env_passes():
    gym = gymnasium_or_skip()
    import axisbench
    from gymnasium.utils.env_checker import check_env
    check_env(axisbench.make(TASK, image_size=SMALL), skip_render_check=True)
    assert "axisbench/PickUpBowl-v0" in gym.registry
    vec = axisbench.make_env(n_envs=2, task=TASK, image_size=SMALL)
    obs, _ = vec.reset(seed=0)
    assert obs["agent_pos"].shape == (2, 8)


def test_the_readmes_python_example_runs(tmp_path):
    """README.md's ```python blocks, run in an empty directory (tests/python/test_docs_commands.py
    runs the shell blocks)."""
    import re
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)
    assert blocks
    for code in blocks:
        p = subprocess.run([paths.PYTHON, "-c", code], cwd=tmp_path, capture_output=True,
                           text=True, timeout=300,
                           env={**__import__("os").environ,
                                "PYTHONPATH": str(ROOT / "python")})
        assert p.returncode == 0, p.stderr
        assert "pick up the black bowl" in p.stdout
    assert (tmp_path / "runs/python/report.json").is_file()
