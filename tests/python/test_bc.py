"""scripts/train_bc.py, scripts/bc_model.py and `serve_policy.py --policy bc`: trains one short
epoch on a tiny dataset the C++ binary generates, checks the checkpoint reloads to identical
outputs, serves it and runs one evaluation episode through it. Run with /usr/bin/python3 -m
pytest (Debian's python3-torch; skipped only where torch cannot be imported)."""

import json
import os
import pathlib
import select
import subprocess
import sys
import time

import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="python3-torch is not installed")

ROOT = pathlib.Path(os.environ.get("AXISBENCH_ROOT") or pathlib.Path(__file__).resolve().parents[2])
BINARY = os.environ.get("AXISBENCH_BINARY", str(ROOT / "build/src/app/axisbench"))
SCRIPTS = ROOT / "scripts"
sys.path.insert(0, str(SCRIPTS))
import bc_model  # noqa: E402

PY = "/usr/bin/python3"
TASK = ROOT / "tasks" / "pick_up_bowl.json"
IMAGE_SIZE = 24          # px: tiny, for speed
MAX_STEPS = 10           # control steps of the evaluation episode
STARTUP_TIMEOUT_S = 60.0
EVAL_TIMEOUT_S = 120.0


def run(cmd, timeout=300, **kw):
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "AXISBENCH_ROOT": str(ROOT)}, **kw)
    assert proc.returncode == 0, f"{cmd} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """(demos.hdf5, checkpoint) trained with --cue, both views, a chunk of 2."""
    if not pathlib.Path(BINARY).exists():
        pytest.fail(f"no axisbench binary at {BINARY}: build it (scripts/build.sh)")
    tmp = tmp_path_factory.mktemp("bc")
    demos = tmp / "demos.hdf5"
    run([BINARY, "demo", "--task", TASK, "--episodes", 2, "--seed", 3, "--workers", 1,
         "--out", demos])
    ckpt = tmp / "policy.pt"
    proc = run([PY, SCRIPTS / "train_bc.py", demos, "--out", ckpt, "--cue", "--chunk", 2,
                "--epochs", 1, "--image-size", IMAGE_SIZE, "--batch-size", 16, "--seed", 1])
    assert "epoch 1/1 loss" in proc.stdout
    assert "training samples/s" in proc.stdout
    return demos, ckpt


def test_checkpoint_holds_config_stats_and_reloads_to_identical_outputs(trained):
    _, ckpt = trained
    predictor = bc_model.Predictor(ckpt)
    config = predictor.config
    assert config["views"] == ["front", "wrist"] and config["cue"] is True
    assert config["image_size"] == IMAGE_SIZE and config["chunk"] == 2
    # Only the first convolution widens: 6 input channels per view.
    assert predictor.model.encoders[0].conv[0].in_channels == 6
    for key in ("action_mean", "action_std", "state_mean", "state_std"):
        assert np.all(np.isfinite(predictor.stats[key]))
    probe = predictor.checkpoint["probe"]
    again = predictor.predict(probe["views"], probe["state"])
    assert again.shape == (len(probe["state"]), 2, bc_model.ACTION_DIM)
    assert np.array_equal(again, probe["actions"])  # bit for bit, as in the training process
    # A second load agrees too, and the un-normalised actions are in the harness's units.
    assert np.array_equal(bc_model.Predictor(ckpt).predict(probe["views"], probe["state"]),
                          probe["actions"])


def test_observation_preprocessing_matches_training(trained):
    """A policy observation (256² images, state with axis-angle) goes through the same
    resizing and state features as the HDF5 samples."""
    import h5py
    demos, ckpt = trained
    predictor = bc_model.Predictor(ckpt)
    with h5py.File(demos, "r") as f:
        obs = f["data/demo_0/obs"]
        message = {
            "observation/image": obs["agentview_rgb"][0],
            "observation/wrist_image": obs["eye_in_hand_rgb"][0],
            "observation/image_axis_cue": obs["agentview_axis_cue"][0],
            "observation/wrist_image_axis_cue": obs["eye_in_hand_axis_cue"][0],
            "observation/state": np.concatenate([obs["ee_pos"][0], obs["ee_ori"][0],
                                                 obs["gripper_states"][0]]).astype(np.float32),
        }
    probe = predictor.checkpoint["probe"]  # sample 0 of the training set is demo_0's step 0
    views, state = bc_model.observation_inputs(message, predictor.config)
    for got, want in zip(views, probe["views"]):
        assert np.array_equal(got[0], want[0])
    np.testing.assert_allclose(state[0], probe["state"][0], atol=1e-6)  # float32 on the wire
    assert predictor.infer(message).shape == (2, bc_model.ACTION_DIM)


def test_axis_angle_sign_flip_gives_the_same_state():
    a = bc_model.state_features([0.4, 0, 0.2], [0, np.pi, 0], [0.05, 0.05])
    b = bc_model.state_features([0.4, 0, 0.2], [0, -np.pi, 0], [0.05, 0.05])
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_served_checkpoint_runs_an_evaluation_episode(trained, tmp_path):
    _, ckpt = trained
    sweep = tmp_path / "one_cell.json"
    sweep.write_text(json.dumps({
        "name": "bc_test", "grid": {"object": "bowl", "center": [0.5, 0.2], "extent": [0.0, 0.0],
                                    "nx": 1, "ny": 1},
        "repeats": 1, "seed": 0, "max_steps": MAX_STEPS, "replan_steps": 1,
        "observation": {"cameras": False}}))
    server = subprocess.Popen(
        [PY, str(SCRIPTS / "serve_policy.py"), "--policy", "bc", "--checkpoint", str(ckpt),
         "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ready, _, _ = select.select([server.stdout], [], [], STARTUP_TIMEOUT_S)
        assert ready, "serve_policy.py did not start"
        line = server.stdout.readline()
        assert line.startswith("serve_policy: listening on ws://"), line
        url = line.split()[-1]
        out = tmp_path / "run"
        run([BINARY, "eval", "--task", TASK, "--sweep", sweep, "--policy", url, "--out", out,
             "--workers", 1, "--quiet"], timeout=EVAL_TIMEOUT_S)
    finally:
        server.terminate()
        _, stderr = server.communicate(timeout=30)
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()
               if line.strip()]
    assert len(records) == 1
    rec = records[0]
    assert rec["error"] is None, rec["error"]
    assert rec["success"] or rec["steps"] == MAX_STEPS
    assert "bc:" in stderr and "queries, inference" in stderr  # the server's timing line
