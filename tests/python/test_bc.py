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

from axisbench import bc_model  # noqa: E402
from conftest import (BINARY, ROOT, SCRIPTS, demo_observation, json_strings,  # noqa: E402
                      policy_server)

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
    assert config["views"] == ["front", "wrist"]
    assert config["cues"] == [{"name": "axis_cue", "kind": "image"}]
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


def test_pooled_encoder_trains_records_itself_and_reloads_exactly(trained, tmp_path):
    demos, _ = trained
    ckpt = tmp_path / "pooled.pt"
    proc = run([PY, SCRIPTS / "train_bc.py", demos, "--out", ckpt, "--encoder", "pooled",
                "--epochs", 1, "--image-size", IMAGE_SIZE, "--batch-size", 16, "--seed", 1])
    assert "pooled encoder" in proc.stdout
    predictor = bc_model.Predictor(ckpt)
    assert predictor.config["encoder"] == "pooled"
    channels = predictor.config["channels"]
    # Pooled features: one per map of the last convolution (spatial softmax gives x and y).
    assert [e.out_dim for e in predictor.model.encoders] == [channels[-1]] * 2
    probe = predictor.checkpoint["probe"]
    assert np.array_equal(predictor.predict(probe["views"], probe["state"]), probe["actions"])


def test_pooled_features_are_the_spatial_mean_and_ignore_where_things_are():
    torch.manual_seed(0)
    encoder = bc_model.ViewEncoder(3, [4, 4, 4, 4], IMAGE_SIZE, "pooled").eval()
    x = torch.rand(2, 3, IMAGE_SIZE, IMAGE_SIZE)
    with torch.no_grad():
        maps = encoder.conv(x)
        features = encoder(x)
        shuffled = maps.flatten(2)[:, :, torch.randperm(maps.shape[2] * maps.shape[3])]
        pooled_shuffled = encoder.pool(shuffled.reshape(maps.shape)).flatten(1)
    torch.testing.assert_close(features, maps.mean(dim=(2, 3)))
    torch.testing.assert_close(pooled_shuffled, features)  # a permutation of the cells: same
    softmax = bc_model.ViewEncoder(3, [4, 4, 4, 4], IMAGE_SIZE, "spatial_softmax").eval()
    with torch.no_grad():
        keypoints = softmax(x)
    assert keypoints.shape == (2, 8) and keypoints.abs().max() <= 1.0  # image coordinates
    with pytest.raises(ValueError, match="encoder 'mean'"):
        bc_model.ViewEncoder(3, [4, 4, 4, 4], IMAGE_SIZE, "mean")


def test_observation_preprocessing_matches_training(trained):
    """A policy observation (256² images, state with axis-angle) goes through the same
    resizing and state features as the HDF5 samples."""
    import h5py
    demos, ckpt = trained
    predictor = bc_model.Predictor(ckpt)
    with h5py.File(demos, "r") as f:
        message = demo_observation(f["data/demo_0/obs"], 0)
    probe = predictor.checkpoint["probe"]  # sample 0 of the training set is demo_0's step 0
    views, rays, state = bc_model.observation_inputs(message, predictor.config)
    assert rays == [None, None]
    for got, want in zip(views, probe["views"]):
        assert np.array_equal(got[0], want[0])
    np.testing.assert_allclose(state[0], probe["state"][0], atol=1e-6)  # float32 on the wire
    assert predictor.infer(message).shape == (2, bc_model.ACTION_DIM)


def test_a_batch_is_answered_as_each_observation_alone(trained):
    """The served BC policy answers a batched request with one forward pass (issue 22): each
    entry's answer is that observation's alone within ACTION_TOLERANCE (oneDNN sums a batch in
    another order); with one pass per entry (--batch-invariant), bit for bit."""
    import h5py
    demos, ckpt = trained
    predictor = bc_model.Predictor(ckpt)
    with h5py.File(demos, "r") as f:
        messages = [demo_observation(f["data/demo_0/obs"], t) for t in range(0, 24, 3)]
    batched = predictor.infer_batch(messages)
    alone = np.stack([predictor.infer(m) for m in messages])
    assert batched.shape == (8, 2, bc_model.ACTION_DIM)
    assert len({a.tobytes() for a in alone}) == 8  # eight different answers
    ACTION_TOLERANCE = 1e-6  # m, rad or gripper units: float32 rounding, no more
    assert np.max(np.abs(batched - alone)) <= ACTION_TOLERANCE
    assert np.array_equal(predictor.infer_batch(messages, one_pass=False), alone)


def test_batched_evaluation_of_the_served_policy_ends_every_episode_as_unbatched(trained, tmp_path):
    """Through the real server and harness: with --batch-invariant, --batch 2 (two groups of
    two episodes per worker) gives every episode's record of --batch 1, bit for bit."""
    _, ckpt = trained
    sweep = tmp_path / "sweep.json"
    sweep.write_text(json.dumps({
        "name": "bc_batch", "grid": {"object": "bowl", "center": [0.5, 0.0],
                                     "extent": [0.2, 0.3], "nx": 2, "ny": 3},
        "max_steps": MAX_STEPS, "replan_steps": 1, "observation": {"cameras": False}}))
    runs = {}
    with policy_server("--policy", "bc", "--checkpoint", str(ckpt), "--max-batch", "2",
                       "--batch-invariant") as url:
        for k in ("1", "2"):
            out = tmp_path / f"k{k}"
            run([BINARY, "eval", "--task", TASK, "--sweep", sweep, "--policy", url, "--out", out,
                 "--quiet", "--batch", k], timeout=EVAL_TIMEOUT_S)
            recs = [json.loads(l) for l in (out / "episodes.jsonl").read_text().splitlines()]
            runs[k] = {r["index"]: (r["steps"], r["actions_hash"], r["error"]) for r in recs}
    assert len(runs["1"]) == 6 and all(e is None for _, _, e in runs["1"].values())
    assert len({h for _, h, _ in runs["1"].values()}) == 6
    assert runs["2"] == runs["1"]


def test_axis_angle_sign_flip_gives_the_same_state():
    a = bc_model.state_features([0.4, 0, 0.2], [0, np.pi, 0], [0.05, 0.05])
    b = bc_model.state_features([0.4, 0, 0.2], [0, -np.pi, 0], [0.05, 0.05])
    np.testing.assert_allclose(a, b, atol=1e-12)


def one_cell_sweep(path, max_steps=MAX_STEPS):
    path.write_text(json.dumps({
        "name": "bc_test", "grid": {"object": "bowl", "center": [0.5, 0.2], "extent": [0.0, 0.0],
                                    "nx": 1, "ny": 1},
        "repeats": 1, "seed": 0, "max_steps": max_steps, "replan_steps": 1,
        "observation": {"cameras": False}}))
    return path


def serve_and_eval(server_args, eval_args, out, task=TASK, max_steps=MAX_STEPS):
    """Starts serve_policy.py with server_args, runs one single-episode eval against it with
    eval_args; -> (episode records, server stderr)."""
    sweep = one_cell_sweep(out.parent / (out.name + "_sweep.json"), max_steps)
    server = subprocess.Popen(
        [PY, str(SCRIPTS / "serve_policy.py"), *map(str, server_args), "--port", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ready, _, _ = select.select([server.stdout], [], [], STARTUP_TIMEOUT_S)
        assert ready, "serve_policy.py did not start"
        line = server.stdout.readline()
        assert line.startswith("serve_policy: listening on ws://"), line
        url = line.split()[-1]
        proc = subprocess.run(
            [str(c) for c in [BINARY, "eval", "--task", task, "--sweep", sweep, "--policy", url,
                              "--out", out, "--workers", 1, "--quiet", *eval_args]],
            capture_output=True, text=True, timeout=EVAL_TIMEOUT_S)
        assert proc.returncode in (0, 1), proc.stderr
    finally:
        server.terminate()
        _, stderr = server.communicate(timeout=30)
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()
               if line.strip()]
    return records, stderr


def test_served_checkpoint_runs_an_evaluation_episode(trained, tmp_path):
    _, ckpt = trained
    records, stderr = serve_and_eval(["--policy", "bc", "--checkpoint", ckpt], [],
                                     tmp_path / "run")
    assert len(records) == 1
    rec = records[0]
    assert rec["error"] is None, rec["error"]
    assert rec["success"] or rec["steps"] == MAX_STEPS
    assert "bc:" in stderr and "queries, inference" in stderr  # the server's timing line


# ------------------------------------------------------------------------------------------
# cues beyond AxisGuide: recorded, trained on, sent and checked

CUE_IMAGE = 48  # px of the small-image task's views


@pytest.fixture(scope="module")
def small_task(tmp_path_factory):
    """pick_up_bowl with CUE_IMAGE² views (the plucker arrays of 256² views are large)."""
    task = json.loads(TASK.read_text())
    for view in ("front", "wrist"):
        task["cameras"][view]["width"] = task["cameras"][view]["height"] = CUE_IMAGE
    path = tmp_path_factory.mktemp("cue_task") / "small_bowl.json"
    path.write_text(json.dumps(task))
    return path


@pytest.fixture(scope="module")
def trained_with_cues(tmp_path_factory, small_task):
    """A checkpoint trained on the front view with the plucker rays and the reticle."""
    tmp = tmp_path_factory.mktemp("bc_cues")
    demos = tmp / "demos.hdf5"
    run([BINARY, "demo", "--task", small_task, "--episodes", 2, "--seed", 4, "--workers", 1,
         "--cues", "axis_cue,plucker,reticle", "--out", demos])
    ckpt = tmp / "policy.pt"
    proc = run([PY, SCRIPTS / "train_bc.py", demos, "--out", ckpt, "--views", "front",
                "--cues", "plucker,reticle", "--epochs", 1, "--image-size", 16,
                "--batch-size", 16, "--seed", 1])
    assert "+ cues plucker,reticle" in proc.stdout
    return demos, ckpt


def test_cue_channels_stack_per_view_and_overlays_replace_the_rgb():
    base = {"views": ["front"], "image_size": 8}
    assert bc_model.view_channels({**base, "cues": []}) == 3
    assert bc_model.view_channels({**base, "cue": True}) == 6  # the first checkpoint format
    assert bc_model.view_channels({**base, "cues": [{"name": "plucker", "kind": "rays"},
                                                    {"name": "trace", "kind": "image"}]}) == 12
    overlay = {**base, "cues": [{"name": "axis_overlay", "kind": "overlay"}]}
    assert bc_model.view_channels(overlay) == 3
    rgb = np.zeros((8, 8, 3), np.uint8)
    drawn = np.full((8, 8, 3), 200, np.uint8)
    images, rays = bc_model.stack_view(rgb, {"axis_overlay": drawn}, overlay)
    assert rays is None and np.array_equal(images, drawn)  # the overlay instead of the RGB
    with pytest.raises(ValueError, match="at most one overlay"):
        bc_model.check_cues([{"name": "a", "kind": "overlay"}, {"name": "b", "kind": "overlay"}])
    assert bc_model.cue_kind({"type": "axis", "inject": "overlay"}) == "overlay"
    assert bc_model.cue_kind({"type": "plucker"}) == "rays"
    assert bc_model.cue_kind({"type": "reticle"}) == "image"


def test_checkpoint_records_its_cues_and_reloads_exactly(trained_with_cues):
    _, ckpt = trained_with_cues
    predictor = bc_model.Predictor(ckpt)
    assert predictor.config["cues"] == [{"name": "plucker", "kind": "rays"},
                                        {"name": "reticle", "kind": "image"}]
    assert predictor.model.encoders[0].conv[0].in_channels == 3 + 3  # RGB + reticle
    assert predictor.model.encoders[0].rays == 6  # the rays: the camera embedding
    probe = predictor.checkpoint["probe"]
    assert probe["rays"][0].dtype == np.float32 and probe["rays"][0].shape[-1] == 6
    again = predictor.predict(probe["views"], probe["state"], probe["rays"])
    assert np.array_equal(again, probe["actions"])


def test_training_on_a_cue_the_file_lacks_names_it(trained_with_cues, tmp_path):
    demos, _ = trained_with_cues
    proc = subprocess.run([PY, str(SCRIPTS / "train_bc.py"), str(demos), "--out",
                           str(tmp_path / "x.pt"), "--cues", "trace"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert "cue 'trace' is not recorded" in proc.stderr


def test_eval_with_cues_delivers_them_to_the_reference_server(small_task, tmp_path):
    keys_file = tmp_path / "keys.json"
    records, _ = serve_and_eval(["--policy", "zero", "--record-keys", keys_file],
                                ["--cues", "plucker,reticle"], tmp_path / "run", task=small_task,
                                max_steps=2)
    assert records[0]["error"] is None, records[0]["error"]
    keys = json.loads(keys_file.read_text())
    for image_key in ("observation/image", "observation/wrist_image"):
        assert keys[image_key + "_plucker"] == {"dtype": "<f4", "shape": [CUE_IMAGE, CUE_IMAGE, 6]}
        assert keys[image_key + "_reticle"] == {"dtype": "|u1", "shape": [CUE_IMAGE, CUE_IMAGE, 3]}
        assert image_key + "_axis_cue" not in keys  # only the cues asked for
    assert keys["observation/image"] == {"dtype": "|u1", "shape": [CUE_IMAGE, CUE_IMAGE, 3]}


def test_served_cue_policy_runs_with_its_cues_and_names_a_missing_one(trained_with_cues,
                                                                     small_task, tmp_path):
    _, ckpt = trained_with_cues
    records, _ = serve_and_eval(["--policy", "bc", "--checkpoint", ckpt],
                                ["--cues", "plucker,reticle"], tmp_path / "with", task=small_task,
                                max_steps=3)
    assert records[0]["error"] is None, records[0]["error"]
    # Without the cues (the task's default: axis_cue only) the harness refuses before any
    # episode: the server advertises the keys its checkpoint reads (observation_keys).
    sweep = one_cell_sweep(tmp_path / "without_sweep.json", 3)
    with policy_server("--policy", "bc", "--checkpoint", ckpt) as url:
        proc = subprocess.run([str(c) for c in [BINARY, "eval", "--task", small_task, "--sweep",
                                                sweep, "--policy", url, "--out",
                                                tmp_path / "without", "--quiet"]],
                              capture_output=True, text=True, timeout=EVAL_TIMEOUT_S)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert "reads \"observation/image_plucker\" (its metadata's observation_keys)" in lines[0]
    # A server that does not say (openpi's) gets every key, and names the one it lacks itself.
    obs = {"observation/image": np.zeros((CUE_IMAGE, CUE_IMAGE, 3), np.uint8),
           "observation/state": np.zeros(8, np.float32)}
    with pytest.raises(KeyError, match="observation/image_plucker.*which the observation lacks"):
        bc_model.Predictor(ckpt).infer(obs)


# ------------------------------------------------------------------------------------------
# plucker rays at the training resolution (plucker_64) and resampled ones

def pinhole_rays(size, full, fx, cx, rotation, centre):
    """[d, c x d] of the pixel centres of a size² grid over the image of a full² pinhole camera
    (fx = fy, principal point (cx, cx); the grid's intrinsics scaled about the image's outer
    edge, the harness's pixel-centre convention), float64."""
    s = size / full
    f, c = fx * s, (cx + 0.5) * s - 0.5
    u, v = np.meshgrid(np.arange(size), np.arange(size))
    r = np.stack([(u - c) / f, (v - c) / f, np.ones((size, size))], axis=-1) @ rotation.T
    d = r / np.linalg.norm(r, axis=-1, keepdims=True)
    return np.concatenate([d, np.cross(centre, d)], axis=-1)


def test_rays_resampled_to_the_image_size_are_the_scaled_cameras_rays():
    full, fx = 256, 0.5 * 256 / np.tan(np.radians(40.0))  # the wrist camera's 80 degrees
    a = 0.7
    rotation = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    centre = np.array([1.4, 0.3, 0.9])
    rays = pinhole_rays(full, full, fx, (full - 1) / 2, rotation, centre).astype(np.float32)
    # direction tolerance (unitless) per target size: the direction of averaged neighbouring
    # rays against the ray through the new pixel centre
    for size, tol in ((64, 1e-4), (37, 5e-4), (24, 1e-3)):
        got = bc_model.resize_rays(rays, size)
        want = pinhole_rays(size, full, fx, (full - 1) / 2, rotation, centre)
        assert got.shape == (size, size, 6) and got.dtype == np.float32
        assert np.abs(got[..., :3] - want[..., :3]).max() < tol, size
        assert np.abs(np.linalg.norm(got[..., :3], axis=-1) - 1).max() < 1e-6  # unit again
        assert np.abs(got[..., 3:] - np.cross(centre, got[..., :3])).max() < 1e-6  # m = c x d
    # A cue already at the image size is used as it is, bit for bit.
    small = want.astype(np.float32)
    assert np.array_equal(bc_model.resize_rays(small, 24), small)


@pytest.fixture(scope="module")
def trained_with_plucker_64(tmp_path_factory):
    """pick_up_bowl at its 256² views recorded with plucker_64; a front-view checkpoint trained
    at 64 px on RGB + those rays."""
    if not pathlib.Path(BINARY).exists():
        pytest.fail(f"no axisbench binary at {BINARY}: build it (scripts/build.sh)")
    tmp = tmp_path_factory.mktemp("bc_plucker_64")
    demos = tmp / "demos.hdf5"
    run([BINARY, "demo", "--task", TASK, "--episodes", 2, "--seed", 5, "--workers", 1,
         "--cues", "axis_cue,plucker_64", "--out", demos])
    ckpt = tmp / "policy.pt"
    proc = run([PY, SCRIPTS / "train_bc.py", demos, "--out", ckpt, "--views", "front",
                "--cues", "plucker_64", "--epochs", 1, "--image-size", 64,
                "--batch-size", 16, "--seed", 2])
    assert "+ cues plucker_64" in proc.stdout
    return demos, ckpt


def test_plucker_64_trains_at_its_size_and_is_served_end_to_end(trained_with_plucker_64,
                                                                 tmp_path):
    import h5py
    demos, ckpt = trained_with_plucker_64
    with h5py.File(demos, "r") as f:
        obs = f["data/demo_0/obs"]
        assert obs["agentview_rgb"].shape[1:] == (256, 256, 3)
        recorded = obs["agentview_plucker_64"]
        assert recorded.shape[1:] == (64, 64, 6) and recorded.dtype == np.float32
        first = recorded[0]
    predictor = bc_model.Predictor(ckpt)
    assert predictor.config["cues"] == [{"name": "plucker_64", "kind": "rays"}]
    assert predictor.config["ray_fusion"] == "embed"  # train_bc.py's default
    assert predictor.model.encoders[0].conv[0].in_channels == 3  # the rays: their own encoder
    assert predictor.model.encoders[0].ray_mlp[0].in_features == 6 * bc_model.RAY_GRID ** 2
    probe = predictor.checkpoint["probe"]
    assert probe["rays"][0].shape[1:] == (64, 64, 6)
    # The recorded rays reach the network untouched (no resampling at their own size).
    _, rays = bc_model.stack_view(np.zeros((256, 256, 3), np.uint8), {"plucker_64": first},
                                  predictor.config)
    assert np.array_equal(rays, first)
    keys_file = tmp_path / "keys.json"
    records, stderr = serve_and_eval(["--policy", "bc", "--checkpoint", ckpt,
                                      "--record-keys", keys_file],
                                     ["--cues", "plucker_64"], tmp_path / "run", max_steps=3)
    assert records[0]["error"] is None, records[0]["error"]
    assert "queries, inference" in stderr
    keys = json.loads(keys_file.read_text())
    assert keys["observation/image"] == {"dtype": "|u1", "shape": [256, 256, 3]}
    assert keys["observation/image_plucker_64"] == {"dtype": "<f4", "shape": [64, 64, 6]}


def ray_net(fusion, encoder="spatial_softmax"):
    config = {**bc_model.DEFAULT_CONFIG, "views": ["front"], "image_size": 16,
              "cues": [{"name": "plucker_64", "kind": "rays"}], "encoder": encoder}
    if fusion is not None:
        config["ray_fusion"] = fusion
    torch.manual_seed(0)
    return bc_model.BCNet(config).eval()


@pytest.mark.parametrize("encoder", bc_model.ENCODERS)
def test_embedded_rays_condition_the_features_without_touching_the_image_path(encoder):
    net = ray_net("embed", encoder)
    enc = net.encoders[0]
    assert enc.conv[0].in_channels == 3 and enc.rays == 6
    image_dim = enc.out_dim - bc_model.RAY_EMBED
    rng = np.random.default_rng(0)
    images = torch.from_numpy(rng.random((2, 3, 16, 16), dtype=np.float32))
    rays_a = torch.from_numpy(rng.normal(size=(2, 6, 16, 16)).astype(np.float32))
    rays_b = rays_a.flip(-1) * 0.5 + 0.3  # another camera
    with torch.no_grad():
        fa = enc(torch.cat([images, rays_a], 1))
        fb = enc(torch.cat([images, rays_b], 1))
        shifted = enc(torch.cat([images.roll(3, -1), rays_a], 1))
    assert fa.shape == (2, enc.out_dim)
    # The image features are the RGB's alone: another camera leaves them exactly as they are ...
    assert torch.equal(fa[:, :image_dim], fb[:, :image_dim])
    # ... and the camera embedding is the rays' alone: it moves with them, not with the image.
    assert (fa[:, image_dim:] - fb[:, image_dim:]).abs().max() > 1e-3
    assert torch.equal(fa[:, image_dim:], shifted[:, image_dim:])
    # Served with one torch thread, a checkpoint reproduces what training (two) computed.
    threads = torch.get_num_threads()
    try:
        outputs = []
        for n in (1, 2, 1):
            torch.set_num_threads(n)
            with torch.no_grad():
                outputs.append(enc(torch.cat([images, rays_a], 1)))
    finally:
        torch.set_num_threads(threads)
    assert torch.equal(outputs[0], outputs[1]) and torch.equal(outputs[0], outputs[2])


def test_checkpoints_without_ray_fusion_stack_rays_into_the_first_convolution(tmp_path):
    old = ray_net(None)  # a checkpoint written before the key existed
    assert bc_model.ray_fusion(old.config) == "concat"
    assert old.encoders[0].conv[0].in_channels == 3 + 6 and old.encoders[0].rays == 0
    stats = {"action_mean": np.zeros(7), "action_std": np.ones(7),
             "state_mean": np.zeros(11), "state_std": np.ones(11)}
    path = tmp_path / "old.pt"
    torch.save(bc_model.make_checkpoint(old, stats, {}), str(path))
    loaded = bc_model.Predictor(path)
    rng = np.random.default_rng(1)
    views = [rng.integers(0, 256, (1, 16, 16, 3), dtype=np.uint8)]
    rays = [rng.normal(size=(1, 16, 16, 6)).astype(np.float32)]
    state = rng.normal(size=(1, 11)).astype(np.float32)
    assert np.array_equal(loaded.predict(views, state, rays),
                          bc_model.predict(old, stats, views, state, rays))
    with pytest.raises(ValueError, match="ray_fusion 'film'"):
        ray_net("film")


def test_a_routed_server_answers_each_prompt_with_its_tasks_checkpoint(trained, tmp_path):
    """serve_policy --route TASK=CHECKPOINT (a suite's tasks behind one server): each entry of a
    batch mixing two prompts gets its own task's checkpoint's answer; an unrouted prompt fails
    the request, naming it."""
    import asyncio
    import h5py
    import websockets
    from axisbench import protocol
    demos, ckpt = trained
    other = tmp_path / "other.pt"  # the same recipe, another seed: other weights
    run([PY, SCRIPTS / "train_bc.py", demos, "--out", other, "--cue", "--chunk", 2,
         "--epochs", 1, "--image-size", IMAGE_SIZE, "--batch-size", 16, "--seed", 2])
    prompts = {t: json.loads((ROOT / "tasks" / f"{t}.json").read_text())["instruction"]
               for t in ("pick_up_bowl", "open_drawer")}
    with h5py.File(demos, "r") as f:
        frames = [demo_observation(f["data/demo_0/obs"], t) for t in (0, 12)]
    batch = [{**m, "prompt": prompts[t]} for m in frames for t in ("pick_up_bowl", "open_drawer")]
    direct = {"pick_up_bowl": bc_model.Predictor(ckpt), "open_drawer": bc_model.Predictor(other)}
    want = [direct[t].infer(m) for m in frames for t in ("pick_up_bowl", "open_drawer")]
    assert not np.allclose(want[0], want[1])  # the two checkpoints answer differently

    async def ask(url, message):
        async with websockets.connect(url, max_size=None, compression=None) as ws:
            metadata = protocol.unpackb(await ws.recv())
            await ws.send(protocol.packb(message))
            reply = await ws.recv()
            return metadata, reply if isinstance(reply, str) else protocol.unpackb(reply)

    with policy_server("--policy", "bc", "--route", f"pick_up_bowl={ckpt}",
                       "--route", f"open_drawer={other}", "--max-batch", "4",
                       "--batch-invariant") as url:
        metadata, reply = asyncio.run(ask(url, {"batch": batch}))
        _, refused = asyncio.run(ask(url, {**frames[0], "prompt": "juggle the plates"}))
    assert set(metadata["routes"]) == {"pick_up_bowl", "open_drawer"}
    got = [r["actions"] for r in reply["batch"]]
    for g, w in zip(got, want):  # one pass per entry (--batch-invariant): bit for bit
        assert np.array_equal(g, w)
    assert isinstance(refused, str) and "no --route for the prompt 'juggle the plates'" in refused


def served_metadata(*server_args):
    """The metadata a server started with `server_args` sends on connecting."""
    import asyncio
    import websockets
    from axisbench import protocol

    async def connect(url):
        async with websockets.connect(url, max_size=None, compression=None) as ws:
            return protocol.unpackb(await ws.recv())

    with policy_server(*server_args) as url:
        return asyncio.run(connect(url))


def test_served_metadata_names_the_checkpoint_without_this_machines_paths(trained, tmp_path):
    """The metadata travels into scorecards (policy_metadata.json): a checkpoint in the checkout
    is named relative to it, one in a study cache's stage by its kind and key, a file outside
    both (here the demonstrations) by its name and a note."""
    import shutil
    from axisbench import paths
    _, ckpt = trained
    inside = ROOT / "results" / "tmp" / f"test_bc_metadata_{os.getpid()}"
    stage = tmp_path / "cache" / "models" / "0123456789abcdef0123"
    stage.mkdir(parents=True)
    (stage / paths.STAGE_RECORD).write_text("{}")
    shutil.copyfile(ckpt, stage / "model.pt")
    try:
        inside.mkdir(parents=True)
        shutil.copyfile(ckpt, inside / "policy.pt")
        plain = served_metadata("--policy", "bc", "--checkpoint", inside / "policy.pt")
        routed = served_metadata("--policy", "bc",
                                 "--route", f"pick_up_bowl={inside / 'policy.pt'}",
                                 "--route", f"open_drawer={stage / 'model.pt'}")
    finally:
        shutil.rmtree(inside, ignore_errors=True)
    relative = str((inside / "policy.pt").relative_to(ROOT))
    assert plain["checkpoint"] == relative
    # The keys the checkpoint reads (--cue, both views), and for a routed server their union
    # with the prompt that routes.
    keys = ["observation/image", "observation/image_axis_cue", "observation/wrist_image",
            "observation/wrist_image_axis_cue", "observation/state"]
    assert plain["observation_keys"] == keys
    assert routed["observation_keys"] == ["prompt", *keys]
    assert plain["demos_file"] == f"demos.hdf5 {paths.OUTSIDE_NOTE}"
    assert routed["routes"]["pick_up_bowl"]["checkpoint"] == relative
    assert routed["routes"]["open_drawer"]["checkpoint"] == "models/0123456789abcdef0123/model.pt"
    for meta in (plain, routed):
        for s in json_strings(meta):
            assert not s.startswith("/") and str(tmp_path) not in s and str(ROOT) not in s, s


@pytest.mark.parametrize("rays", [False, True])
def test_fused_augmentation_gives_the_per_sample_shift_bit_for_bit(rays):
    """train_bc.augmented_views (one gather from the uint8 arrays) against its definition,
    random_shift of the float tensors one sample at a time, from the same generator state:
    equal tensors, equal layout, and the generator left in the same state (the next batch's
    offsets too). Non-square images and unsorted, repeated indices (as DP's frame pairs)."""
    from axisbench import train_bc
    rng = np.random.default_rng(5)
    views = [rng.integers(0, 256, (30, 12, 10, 6), dtype=np.uint8) for _ in range(2)]
    ray_arrays = [rng.standard_normal((30, 12, 10, 6)).astype(np.float32) if rays else None
                  for _ in range(2)]
    data = {"views": views, "rays": ray_arrays}
    idx = np.array([7, 3, 3, 29, 0, 12])
    for pad in (0, 1, 4, 11):  # 11: offsets past the image's own size are clamped too
        g_fused, g_loop = torch.Generator().manual_seed(9), torch.Generator().manual_seed(9)
        fused = train_bc.augmented_views(data, idx, pad, g_fused)
        loop = [train_bc.random_shift(
            bc_model.images_to_tensor(v[idx], None if r is None else r[idx]), pad, g_loop)
            for v, r in zip(views, ray_arrays)]
        for a, b in zip(fused, loop):
            assert a.dtype == b.dtype == torch.float32
            assert a.shape == b.shape == (len(idx), 12 if rays else 6, 12, 10)
            assert torch.equal(a, b), f"pad {pad}"
            if pad > 0:
                assert a.is_contiguous() and b.is_contiguous()
        assert torch.equal(torch.randint(0, 100, (4,), generator=g_fused),
                           torch.randint(0, 100, (4,), generator=g_loop))
    # The shift does move pixels: with pad 4, some sample differs from its unshifted image.
    shifted = train_bc.augmented_views(data, idx, 4, torch.Generator().manual_seed(9))[0]
    assert not torch.equal(shifted, bc_model.images_to_tensor(views[0][idx], ray_arrays[0][idx]
                                                              if rays else None))


@pytest.fixture(scope="module")
def trained_multitask(tmp_path_factory, trained):
    """(demo files, checkpoint): one model on pick_up_bowl's demos and open_drawer's, reading
    the prompt (two files: a multi-task model), both views, a chunk of 2."""
    tmp = tmp_path_factory.mktemp("bc_multitask")
    drawer = tmp / "drawer.hdf5"
    run([BINARY, "demo", "--task", ROOT / "tasks" / "open_drawer.json", "--episodes", 1,
         "--seed", 4, "--workers", 1, "--out", drawer])
    ckpt = tmp / "multitask.pt"
    proc = run([PY, SCRIPTS / "train_bc.py", trained[0], drawer, "--out", ckpt, "--chunk", 2,
                "--steps", 6, "--image-size", IMAGE_SIZE, "--batch-size", 16, "--seed", 1])
    assert "of 2 tasks (2 files)" in proc.stdout
    return [trained[0], drawer], ckpt


def task_instruction(name):
    return json.loads((ROOT / "tasks" / f"{name}.json").read_text())["instruction"]


def test_a_multitask_model_answers_each_prompt_with_its_tasks_actions(trained_multitask):
    """Two prompts in one batch: the same observation gets each task's own answer (different
    ones), each as that prompt alone gives it (float32 rounding, the batch summed in another
    order); the training probe (the first sample of each task) reloads bit for bit; a prompt
    the model was not trained on is refused, naming the ones it knows."""
    import h5py
    files, ckpt = trained_multitask
    predictor = bc_model.Predictor(ckpt)
    prompts = sorted([task_instruction("pick_up_bowl"), task_instruction("open_drawer")])
    assert predictor.config["prompts"] == prompts
    probe = predictor.checkpoint["probe"]
    assert sorted(probe["task"].tolist()) == [0, 1]
    assert np.array_equal(predictor.predict(probe["views"], probe["state"], probe["rays"],
                                            probe["task"]), probe["actions"])
    with h5py.File(files[0], "r") as f:
        obs = demo_observation(f["data/demo_0/obs"], 5)
    batch = [dict(obs, prompt=prompts[0]), dict(obs, prompt=prompts[1]),
             dict(obs, prompt=prompts[0])]
    together = predictor.infer_batch(batch)
    alone = np.stack([predictor.infer(m) for m in batch])
    ACTION_TOLERANCE = 1e-6  # float32 rounding of a batched forward pass, no more
    assert np.max(np.abs(together - alone)) <= ACTION_TOLERANCE
    assert np.array_equal(alone[0], alone[2])
    assert np.max(np.abs(alone[0] - alone[1])) > 1e-4  # the prompt changes the answer
    with pytest.raises(ValueError, match="not trained on the prompt 'open the fridge'.*knows"):
        predictor.infer(dict(obs, prompt="open the fridge"))
    with pytest.raises(ValueError, match="not trained on the prompt None"):
        predictor.infer(obs)


def test_a_served_multitask_model_answers_a_batch_of_two_prompts(trained_multitask):
    """Through the real server (--max-batch): a batched request holding both prompts is
    answered per entry as the model answers each prompt in process, and an unknown prompt fails
    the request with a text frame that names it."""
    import asyncio
    import h5py
    import websockets
    from axisbench import protocol
    files, ckpt = trained_multitask
    predictor = bc_model.Predictor(ckpt)
    with h5py.File(files[1], "r") as f:
        obs = demo_observation_without_cues(f["data/demo_0/obs"], 3)
    prompts = predictor.config["prompts"]
    batch = [dict(obs, prompt=p) for p in prompts]

    async def ask(url, message):
        async with websockets.connect(url, max_size=None, compression=None) as ws:
            await asyncio.wait_for(ws.recv(), 30)
            await ws.send(protocol.packb(message))
            frame = await asyncio.wait_for(ws.recv(), 30)
            return frame if isinstance(frame, str) else protocol.unpackb(frame)

    with policy_server("--policy", "bc", "--checkpoint", ckpt, "--max-batch", 4) as url:
        reply = asyncio.run(ask(url, {"batch": batch}))
        bad = asyncio.run(ask(url, dict(obs, prompt="open the fridge")))
    got = np.stack([np.asarray(r["actions"]) for r in reply["batch"]])
    np.testing.assert_allclose(got, predictor.infer_batch(batch), atol=1e-6)
    assert np.max(np.abs(got[0] - got[1])) > 1e-4
    assert isinstance(bad, str) and "open the fridge" in bad


def demo_observation_without_cues(obs, t):
    """demo_observation of a file recorded without cues: the views and the state only."""
    return {"observation/image": obs["agentview_rgb"][t],
            "observation/wrist_image": obs["eye_in_hand_rgb"][t],
            "observation/state": np.concatenate([obs["ee_pos"][t], obs["ee_ori"][t],
                                                 obs["gripper_states"][t]]).astype(np.float32)}


def test_temporal_ensemble_is_the_weighted_mean_of_the_chunks_for_each_step():
    """ACT's rule by hand: at step t, every stored chunk that covers t, weights exp(-m i) with
    i = 0 the oldest; chunks that ended are dropped."""
    from axisbench.serve.bc import TemporalEnsemble
    ens, stream = TemporalEnsemble(0.5), {}
    chunks = [np.arange(6, dtype=np.float32).reshape(3, 2) + 10 * q for q in range(4)]
    got = [ens.action(stream, q, chunks[q]) for q in range(4)]
    assert np.array_equal(got[0], chunks[0][0])
    w = np.exp(-0.5 * np.arange(3))
    c = [x.astype(np.float64) for x in chunks]
    want3 = (w[0] * c[1][2] + w[1] * c[2][1] + w[2] * c[3][0]) / w.sum()
    np.testing.assert_allclose(got[3], want3, rtol=0, atol=1e-12)
    assert [q for q, _ in stream["chunks"]] == [1, 2, 3]  # chunk 0 covers steps 0-2 only
    plain = TemporalEnsemble(0.0).action({"chunks": [(0, chunks[0])]}, 1, chunks[1])
    np.testing.assert_allclose(plain, (chunks[0][1] + chunks[1][0]) / 2)
    with pytest.raises(ValueError):
        TemporalEnsemble(-1)


def test_a_served_temporal_ensemble_answers_as_in_process_and_resets_between_episodes(trained):
    """Through the real server (--temporal-ensemble 0.3): two episodes on one connection, then
    the first again, each step's reply the ensemble of the checkpoint's chunks computed here
    from the Predictor; a new episode (step 0) starts from its own chunk alone, the episodes
    keyed by observation/episode do not mix, and an observation without a step is refused."""
    import asyncio
    import h5py
    import websockets
    from axisbench import protocol
    from axisbench.serve.bc import TemporalEnsemble
    demos, ckpt = trained
    predictor = bc_model.Predictor(ckpt)
    with h5py.File(demos, "r") as f:
        frames = [demo_observation(f["data/demo_0/obs"], t) for t in range(6)]
    # episode 7 steps 0-3, episode 8 steps 0-1 interleaved, then episode 7 again from step 0
    plan = [(7, 0), (7, 1), (8, 0), (7, 2), (8, 1), (7, 3), (7, 0), (7, 1)]
    messages = [dict(frames[(e + s) % 6], **{"observation/step": np.int64(s),
                                            "observation/episode": np.int64(e)})
                for e, s in plan]
    ens, streams_here, want = TemporalEnsemble(0.3), {}, []
    for (e, s), m in zip(plan, messages):
        stream = streams_here.setdefault(e, {})
        if s == 0:
            stream.clear()
        want.append(ens.action(stream, s, predictor.infer(m)))

    async def ask(url):
        async with websockets.connect(url, max_size=None, compression=None) as ws:
            meta = protocol.unpackb(await asyncio.wait_for(ws.recv(), 30))
            replies = []
            for m in messages + [frames[0]]:
                await ws.send(protocol.packb(m))
                frame = await asyncio.wait_for(ws.recv(), 30)
                replies.append(frame if isinstance(frame, str) else protocol.unpackb(frame))
            return meta, replies

    with policy_server("--policy", "bc", "--checkpoint", ckpt, "--temporal-ensemble", 0.3) as url:
        meta, replies = asyncio.run(ask(url))
    assert meta["action_horizon"] == 1 and meta["temporal_ensemble"] == 0.3
    assert meta["observation_keys"][-2:] == ["observation/step", "observation/episode"]
    got = [np.asarray(r["actions"]) for r in replies[:-1]]
    assert all(g.shape == (bc_model.ACTION_DIM,) for g in got)
    ACTION_TOLERANCE = 1e-6  # float32 on the wire
    for g, w in zip(got, want):
        np.testing.assert_allclose(g, w, rtol=0, atol=ACTION_TOLERANCE)
    chunk0 = predictor.infer(messages[6])  # the second start of episode 7: its own chunk only
    np.testing.assert_allclose(got[6], chunk0[0], rtol=0, atol=ACTION_TOLERANCE)
    assert np.max(np.abs(got[1] - predictor.infer(messages[1])[0])) > 1e-6  # an ensemble
    assert isinstance(replies[-1], str) and "observation/step" in replies[-1]


def test_the_harness_sends_a_multitask_model_its_prompt_and_an_ensemble_its_steps(
        trained_multitask, trained, tmp_path):
    """Through `axisbench eval`, which sends only the keys a server advertises: the multi-task
    model advertises the prompt and answers every step (no episode error), the temporal
    ensemble advertises the step and episode keys and is asked at every control step (one
    action a reply: as many queries as steps)."""
    files, ckpt = trained_multitask
    assert bc_model.Predictor(ckpt).config["prompts"]
    keys = bc_model.observation_keys(bc_model.Predictor(ckpt).config)
    assert keys[-1] == bc_model.PROMPT_KEY and "observation/image_axis_cue" not in keys
    records, _ = serve_and_eval(["--policy", "bc", "--checkpoint", ckpt], [], tmp_path / "mt")
    assert len(records) == 1 and records[0]["error"] is None, records
    assert records[0]["success"] or records[0]["steps"] == MAX_STEPS
    stats = tmp_path / "ens_stats.json"
    records, _ = serve_and_eval(["--policy", "bc", "--checkpoint", trained[1],
                                 "--temporal-ensemble", 0.01, "--stats", stats], [],
                                tmp_path / "ens")
    assert len(records) == 1 and records[0]["error"] is None, records
    assert json.loads(stats.read_text())["queries"] == records[0]["steps"] == MAX_STEPS
