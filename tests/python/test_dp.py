"""Diffusion Policy (axisbench.dp_model, train_bc.py --policy dp, serve_policy.py --policy dp):
the forward process against its closed form, the DDIM sampler against a toy Gaussian, a tiny DP
overfitting ten demonstrations the C++ binary records and replaying them through the real
server, determinism, the checkpoint check and the errors that name a missing key. Run with
/usr/bin/python3 -m pytest (Debian's python3-torch)."""

import asyncio
import json
import os
import pathlib
import subprocess

import h5py
import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="python3-torch is not installed")
websockets = pytest.importorskip("websockets")

from axisbench import dp_model, protocol  # noqa: E402
from conftest import BINARY, ROOT, SCRIPTS, demo_observation, policy_server  # noqa: E402

PY = "/usr/bin/python3"
TASK = ROOT / "tasks" / "pick_up_bowl.json"
DEMOS = 10
IMAGE_SIZE = 24          # px: tiny, for speed
REPLY_TIMEOUT_S = 60.0

# The toy Gaussian of the sampler test (normalised action units) and its tolerances.
TOY_MEAN = np.array([0.3, -0.2, 0.0, 0.5])
TOY_STD = np.array([0.3, 0.5, 0.25, 0.4])
SAMPLES = 20000
SAMPLING_MEAN_TOL = 0.01      # the sampler against the affine recursion: 5 standard errors
SAMPLING_STD_REL_TOL = 0.03   # of 20000 draws are 0.0035 (mean) and 2.5 % (std)
TOY_MEAN_TOL = 0.01           # 100 steps against the toy itself
TOY_STD_REL_TOL = 0.05
DDIM10_MEAN_TOL = 0.03        # 10 steps (what the server runs) against the toy
DDIM10_STD_SHRINK = 0.3       # 10 steps narrow it, by less than 30 %
CLIP_MEAN_TOL = 0.03          # 100 steps with the predicted clean sample clipped to [-1, 1]

# The overfit test: served chunks against the demonstrated actions (metres per control step).
# Diffusion training converges slowly (the noise-prediction loss is still 0.06 after these
# steps), so this is a loose replay: the expert's steps are about 13 mm.
OVERFIT_STEPS = 2000
REPLAY_POS_MEAN_TOL_M = 0.004   # mean |error| of dx, dy, dz over every executed action
BASELINE_FACTOR = 0.7           # and below 0.7 x the error of always answering the mean action


def run(cmd, timeout=300):
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})
    assert proc.returncode == 0, f"{cmd} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc


# ------------------------------------------------------------------------------------------
# the schedule and the sampler, without a network


def test_forward_process_matches_its_closed_form():
    sched = dp_model.Schedule(100)
    T, s = sched.timesteps, dp_model.COSINE_S

    def f(t):
        return np.cos((t / T + s) / (1 + s) * np.pi / 2) ** 2
    uncapped = sched.betas.numpy() < dp_model.BETA_MAX
    steps = np.arange(T)[uncapped]
    # alpha_bar_t = prod (1 - beta_i) is the schedule's closed form f(t + 1) / f(0) ...
    np.testing.assert_allclose(sched.alphas_bar.numpy()[steps], f(steps + 1) / f(0), rtol=1e-10)
    assert uncapped[:-1].all()  # (only the last beta is capped)
    # ... and running the Markov chain x_t = sqrt(1 - beta_t) x_{t-1} + sqrt(beta_t) z step by
    # step gives q(x_t | x_0) = N(sqrt(alpha_bar_t) x_0, 1 - alpha_bar_t), what q_sample draws.
    gen = torch.Generator().manual_seed(0)
    n = 20000
    x0 = torch.tensor([0.8, -0.5, 0.0], dtype=torch.float64)
    x = x0.expand(n, 3).clone()
    for t in range(T - 1):
        beta = sched.betas[t]
        x = (1 - beta).sqrt() * x + beta.sqrt() * torch.randn(n, 3, generator=gen,
                                                              dtype=torch.float64)
        if t in (5, 40, 80, T - 2):
            ab = float(sched.alphas_bar[t])
            mean_tol = 5 * np.sqrt((1 - ab) / n)        # five standard errors
            var_tol = 5 * (1 - ab) * np.sqrt(2 / (n - 1))
            np.testing.assert_allclose(x.mean(0).numpy(), np.sqrt(ab) * x0.numpy(), atol=mean_tol)
            np.testing.assert_allclose(x.var(0).numpy(), np.full(3, 1 - ab), atol=var_tol)
            closed = sched.q_sample(x0.expand(n, 3), torch.full((n,), t),
                                    torch.randn(n, 3, generator=gen, dtype=torch.float64))
            np.testing.assert_allclose(closed.mean(0).numpy(), np.sqrt(ab) * x0.numpy(),
                                       atol=mean_tol)
            np.testing.assert_allclose(closed.var(0).numpy(), np.full(3, 1 - ab), atol=var_tol)


def ideal_ddim_moments(sched, steps):
    """(mean, std) of what deterministic DDIM from x = z ~ N(0, 1) gives with the ideal noise
    predictor of the toy Gaussian, computed apart from the sampler: every step is affine in x
    (x = A z + B), so the output is N(B, A^2)."""
    A, B = np.ones_like(TOY_MEAN), np.zeros_like(TOY_MEAN)
    visited = sched.ddim_timesteps(steps)
    for i, t in enumerate(visited):
        ab = float(sched.alphas_bar[t])
        ab_prev = float(sched.alphas_bar[visited[i + 1]]) if i + 1 < len(visited) else 1.0
        c = np.sqrt(1 - ab) / (ab * TOY_STD ** 2 + 1 - ab)     # eps = c (x - sqrt(ab) m)
        eps_a, eps_b = c * A, c * (B - np.sqrt(ab) * TOY_MEAN)
        x0_a, x0_b = (A - np.sqrt(1 - ab) * eps_a) / np.sqrt(ab), \
            (B - np.sqrt(1 - ab) * eps_b) / np.sqrt(ab)
        A = np.sqrt(ab_prev) * x0_a + np.sqrt(1 - ab_prev) * eps_a
        B = np.sqrt(ab_prev) * x0_b + np.sqrt(1 - ab_prev) * eps_b
    return B, np.abs(A)


def test_ddim_with_a_perfect_noise_predictor_denoises_to_the_toy_gaussian():
    """For x0 ~ N(m, s^2) the ideal noise prediction is E[eps | x_t] =
    sqrt(1 - ab) (x_t - sqrt(ab) m) / (ab s^2 + 1 - ab). With it, the sampler's samples have
    the moments the DDIM update implies, and over the full schedule those are the toy's."""
    sched = dp_model.Schedule(100)
    m = torch.tensor(TOY_MEAN)
    var = torch.tensor(TOY_STD) ** 2

    def perfect(x, t):
        ab = sched.alphas_bar[t]
        return (1 - ab).sqrt() * (x - ab.sqrt() * m) / (ab * var + 1 - ab)
    noise = torch.randn(SAMPLES, len(TOY_MEAN), generator=torch.Generator().manual_seed(1),
                        dtype=torch.float64)
    assert sched.ddim_timesteps(10) == [90, 80, 70, 60, 50, 40, 30, 20, 10, 0]
    for steps in (10, 100):
        out = sched.ddim_sample(perfect, noise, steps, clip=False).numpy()
        mean, std = ideal_ddim_moments(sched, steps)
        np.testing.assert_allclose(out.mean(0), mean, atol=SAMPLING_MEAN_TOL)
        np.testing.assert_allclose(out.std(0), std, rtol=SAMPLING_STD_REL_TOL)
        if steps == 100:
            np.testing.assert_allclose(out.mean(0), TOY_MEAN, atol=TOY_MEAN_TOL)
            np.testing.assert_allclose(out.std(0), TOY_STD, rtol=TOY_STD_REL_TOL)
        else:  # ten coarse steps narrow the distribution: what the served sampler does
            assert np.all(std < TOY_STD) and np.all(std > (1 - DDIM10_STD_SHRINK) * TOY_STD)
            np.testing.assert_allclose(out.mean(0), TOY_MEAN, atol=DDIM10_MEAN_TOL)
    # Clipping the predicted clean sample to [-1, 1] (what the server does) pulls in the tails
    # (the last dimension has 11 % of its mass above 1) and little else.
    clipped = sched.ddim_sample(perfect, noise, 100, clip=True).numpy()
    np.testing.assert_allclose(clipped.mean(0), TOY_MEAN, atol=CLIP_MEAN_TOL)
    assert clipped.max() <= 1.0 + 1e-9 and clipped.min() >= -1.0 - 1e-9
    # A predictor that ignores the data leaves the noise's moments: the checks can fail.
    wrong = sched.ddim_sample(lambda x, t: torch.zeros_like(x), noise, 10, clip=False).numpy()
    assert np.abs(wrong.std(0) - TOY_STD).max() > 0.5


def test_previous_frame_is_obs_stride_back_within_its_demonstration():
    demo = np.array([0, 0, 0, 0, 0, 1, 1, 1])
    step = np.array([0, 1, 2, 3, 4, 0, 1, 2])
    assert dp_model.previous_index(demo, step, 2).tolist() == [0, 0, 0, 1, 2, 5, 5, 5]


# ------------------------------------------------------------------------------------------
# trained on demonstrations


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    if not pathlib.Path(BINARY).exists():
        pytest.fail(f"no axisbench binary at {BINARY}: build it (scripts/build.sh)")
    path = tmp_path_factory.mktemp("dp_demos") / "demos.hdf5"
    run([BINARY, "demo", "--task", TASK, "--episodes", DEMOS, "--seed", 3, "--workers", 1,
         "--out", path])
    return path


@pytest.fixture(scope="module")
def bc_encoder(demos):
    """A BC checkpoint (both views + axis_cue) whose encoders the DP freezes."""
    path = demos.parent / "bc.pt"
    run([PY, SCRIPTS / "train_bc.py", demos, "--out", path, "--cue", "--epochs", 4,
         "--image-size", IMAGE_SIZE, "--batch-size", 16, "--shift", 0, "--seed", 1,
         "--threads", 1])
    return path


def train_dp(demos, bc, out, steps, seed=1, *extra):
    return run([PY, SCRIPTS / "train_bc.py", demos, "--out", out, "--policy", "dp",
                "--encoder", f"frozen:{bc}", "--steps", steps, "--batch-size", 32,
                "--down-dims", "16,32", "--lr", 3e-3, "--seed", seed, "--threads", 1, *extra])


@pytest.fixture(scope="module")
def overfit(demos, bc_encoder):
    path = demos.parent / "dp.pt"
    proc = train_dp(demos, bc_encoder, path, OVERFIT_STEPS)
    assert "frozen encoder features of" in proc.stdout and "training samples/s" in proc.stdout
    return path


def observation(obs, t, step=None, drop=()):
    message = {**demo_observation(obs, t), "prompt": "pick up the bowl"}
    if step is not None:
        message["observation/step"] = step
    for k in drop:
        message.pop(k)
    return message


async def _query(url, messages):
    """Sends each message over one connection -> (metadata, replies); a text frame (the
    server's error) ends the list as a str."""
    async with websockets.connect(url, max_size=None, compression=None) as ws:
        meta = protocol.unpackb(await asyncio.wait_for(ws.recv(), REPLY_TIMEOUT_S))
        replies = []
        for m in messages:
            await ws.send(protocol.packb(m))
            reply = await asyncio.wait_for(ws.recv(), REPLY_TIMEOUT_S)
            if isinstance(reply, str):
                replies.append(reply)
                break
            replies.append(protocol.unpackb(reply))
        return meta, replies


def query(url, messages):
    return asyncio.run(_query(url, messages))


def replay_messages(demos, n_exec, with_step=True):
    """Every demonstration's observations at the steps the harness would query (0, 8, ...),
    and the actions each executed chunk should be."""
    messages, wanted = [], []
    with h5py.File(demos, "r") as f:
        for name in sorted(f["data"], key=lambda k: int(k.split("_")[1])):
            g = f["data"][name]
            actions = g["actions"][()]
            for t in range(0, len(actions), n_exec):
                messages.append(observation(g["obs"], t, t if with_step else None))
                wanted.append(actions[np.minimum(np.arange(t, t + n_exec), len(actions) - 1)])
    return messages, np.stack(wanted)


def test_served_dp_replays_the_ten_demonstrations_it_overfitted(demos, overfit):
    ckpt = torch.load(str(overfit), map_location="cpu")
    assert ckpt["policy"] == "dp" and ckpt["format"] == dp_model.CHECKPOINT_FORMAT
    assert ckpt["config"]["encoder_mode"] == "frozen"
    assert ckpt["config"]["horizon"] == 16 and ckpt["config"]["n_action_steps"] == 8
    assert ckpt["config"]["cues"] == [{"name": "axis_cue", "kind": "image"}]
    n_exec = ckpt["config"]["n_action_steps"]
    messages, wanted = replay_messages(demos, n_exec)
    with policy_server("--policy", "dp", "--checkpoint", overfit) as url:
        meta, replies = query(url, messages)
    assert meta["policy"] == "dp" and meta["action_horizon"] == n_exec
    assert all(isinstance(r, dict) for r in replies), replies[-1]
    got = np.stack([r["actions"] for r in replies])
    assert got.shape == wanted.shape and got.dtype == np.float32
    err_m = np.abs(got[..., :3] - wanted[..., :3]).mean()
    flat = wanted.reshape(-1, 7)
    baseline_m = np.abs(flat[:, :3] - flat[:, :3].mean(0)).mean()
    print(f"dp replay: mean |dxyz error| {err_m * 1e3:.2f} mm over {len(got)} chunks; "
          f"the mean action's {baseline_m * 1e3:.2f} mm")
    assert err_m < REPLAY_POS_MEAN_TOL_M, (err_m, baseline_m)
    assert err_m < BASELINE_FACTOR * baseline_m, (err_m, baseline_m)


def test_same_seed_same_checkpoint_and_actions_new_episode_by_step_or_start_pose(demos,
                                                                                 bc_encoder):
    a, b, c = (demos.parent / f"seed_{x}.pt" for x in ("a", "b", "c"))
    train_dp(demos, bc_encoder, a, 20, 5, "--snapshots", "10")
    train_dp(demos, bc_encoder, b, 20, 5)
    train_dp(demos, bc_encoder, c, 20, 6)
    sa, sb, sc = (torch.load(str(p), map_location="cpu") for p in (a, b, c))
    assert sa["state_dict"].keys() == sb["state_dict"].keys()
    for k in sa["state_dict"]:  # (writing a snapshot on the way changes nothing)
        assert torch.equal(sa["state_dict"][k], sb["state_dict"][k]), k
    assert np.array_equal(sa["probe"]["actions"], sb["probe"]["actions"])
    snap = torch.load(str(a.with_name("seed_a_step10.pt")), map_location="cpu")
    assert snap["train"]["steps"] == 10 and snap["train"]["scheduled_steps"] == 20
    assert json.loads(a.with_name("seed_a_step10.json").read_text())["steps"] == 10
    assert any(not torch.equal(snap["state_dict"][k], sa["state_dict"][k])
               for k in sa["state_dict"] if k.startswith("unet."))
    # Another seed, other weights (the U-Net's; the frozen encoders are the BC's in both).
    unet = [k for k in sa["state_dict"] if k.startswith("unet.")]
    assert any(not torch.equal(sa["state_dict"][k], sc["state_dict"][k]) for k in unet)
    assert all(torch.equal(sa["state_dict"][k], sc["state_dict"][k])
               for k in sa["state_dict"] if k.startswith("encoders."))
    # A reloaded checkpoint reproduces its training probe bit for bit.
    pred = dp_model.DPPredictor(a)
    p = sa["probe"]
    cur = dp_model.frame_features(pred.model, p["views"], p["rays"], p["state"], pred.stats)
    assert np.array_equal(pred.predict(cur, cur, [0] * len(cur)), p["actions"])

    with h5py.File(demos, "r") as f:
        obs0, obs1 = f["data/demo_0/obs"], f["data/demo_1/obs"]
        ep0 = [observation(obs0, 0), observation(obs0, 8)]
        ep1 = [observation(obs1, 0), observation(obs1, 8)]
        with_step = [observation(obs0, 0, 0), observation(obs0, 8, 8),
                     observation(obs0, 0, 0), observation(obs0, 8, 8)]
    with policy_server("--policy", "dp", "--checkpoint", a) as url:
        _, first = query(url, ep0 + ep1 + ep0)   # no step key: the start pose starts episodes
        _, stepped = query(url, with_step)
    with policy_server("--policy", "dp", "--checkpoint", b) as url:
        _, again = query(url, ep0)
    acts = [r["actions"] for r in first]
    # The same observation sequence, the same actions: on one connection after another
    # episode, and from the other checkpoint of the same seed in another server.
    assert np.array_equal(acts[0], acts[4]) and np.array_equal(acts[1], acts[5])
    assert np.array_equal(acts[0], again[0]["actions"])
    assert np.array_equal(acts[1], again[1]["actions"])
    assert not np.array_equal(acts[0], acts[2])  # another scene, other actions
    s = [r["actions"] for r in stepped]
    assert np.array_equal(s[0], s[2]) and np.array_equal(s[1], s[3])  # step 0: a new episode
    assert np.array_equal(s[0], acts[0]) and np.array_equal(s[1], acts[1])


def test_missing_view_or_cue_is_named_and_checkpoint_kinds_are_checked(demos, bc_encoder,
                                                                        tmp_path):
    ckpt = tmp_path / "dp.pt"
    train_dp(demos, bc_encoder, ckpt, 2)
    with h5py.File(demos, "r") as f:
        obs = f["data/demo_0/obs"]
        no_cue = observation(obs, 0, drop=["observation/wrist_image_axis_cue"])
        no_view = observation(obs, 0, drop=["observation/image"])
    with policy_server("--policy", "dp", "--checkpoint", ckpt) as url:
        _, r1 = query(url, [no_cue])
        _, r2 = query(url, [no_view])
    assert isinstance(r1[0], str) and "observation/wrist_image_axis_cue" in r1[0]
    assert "dp policy trained with cue 'axis_cue'" in r1[0]
    assert isinstance(r2[0], str) and "dp policy needs observation/image (view 'front')" in r2[0]
    # A BC checkpoint served as dp, and a DP one as bc: one line naming the mismatch.
    for policy, path, text in (("dp", bc_encoder, "a bc checkpoint: serve it with --policy bc"),
                               ("bc", ckpt, "a dp checkpoint, not a bc one: serve it with "
                                            "--policy dp")):
        proc = subprocess.run([PY, str(SCRIPTS / "serve_policy.py"), "--policy", policy,
                               "--checkpoint", str(path), "--port", "0"],
                              capture_output=True, text=True, timeout=120,
                              env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})
        assert proc.returncode != 0
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and text in lines[0], proc.stderr
    # And --encoder frozen: wants a BC checkpoint.
    proc = subprocess.run([PY, str(SCRIPTS / "train_bc.py"), str(demos), "--out",
                           str(tmp_path / "x.pt"), "--policy", "dp", "--encoder",
                           f"frozen:{ckpt}"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "not a BC checkpoint" in proc.stderr


def test_end_to_end_dp_trains_its_encoders_and_is_served(demos, tmp_path):
    ckpt = tmp_path / "e2e.pt"
    proc = run([PY, SCRIPTS / "train_bc.py", demos, "--out", ckpt, "--policy", "dp",
                "--views", "front", "--image-size", 16, "--steps", 3, "--batch-size", 8,
                "--down-dims", "16,32", "--seed", 2, "--threads", 1])
    assert "frozen" not in proc.stdout
    facts = json.loads(ckpt.with_suffix(".json").read_text())
    assert facts["policy"] == "dp" and facts["encoder_mode"] == "end_to_end"
    assert facts["trainable_parameters"] == facts["parameters"] and facts["steps"] == 3
    pred = dp_model.DPPredictor(ckpt)
    assert pred.config["views"] == ["front"] and pred.config["cues"] == []
    p = pred.checkpoint["probe"]
    cur = dp_model.frame_features(pred.model, p["views"], p["rays"], p["state"], pred.stats)
    assert np.array_equal(pred.predict(cur, cur, [0] * len(cur)), p["actions"])
    with h5py.File(demos, "r") as f:
        message = observation(f["data/demo_0/obs"], 0)
    with policy_server("--policy", "dp", "--checkpoint", ckpt) as url:
        meta, replies = query(url, [message])
    assert meta["dp_config"]["encoder_mode"] == "end_to_end"
    assert replies[0]["actions"].shape == (8, 7) and np.isfinite(replies[0]["actions"]).all()


BATCH_ACTION_TOL = 1e-5  # harness units: one batched forward against single ones (kernel blocking)


def test_infer_batch_keeps_one_history_per_entry(demos, bc_encoder, tmp_path):
    import argparse
    from axisbench.serve.dp import DPPolicy
    ckpt = tmp_path / "dp.pt"
    train_dp(demos, bc_encoder, ckpt, 5)
    args = argparse.Namespace(checkpoint=str(ckpt), threads=1, action_dim=7, chunk=None,
                              batch_invariant=False)
    with h5py.File(demos, "r") as f:
        a = [observation(f["data/demo_0/obs"], t) for t in (0, 8, 16)]
        b = [observation(f["data/demo_3/obs"], t) for t in (0, 8, 16)]
    batched = DPPolicy(args)
    together = [batched.infer_batch([x, y]) for x, y in zip(a, b)]
    alone = []
    for episode in (a, b):
        single = DPPolicy(args)
        alone.append([single.infer(x)["actions"] for x in episode])
    for t in range(3):
        for entry in (0, 1):
            np.testing.assert_allclose(together[t][entry]["actions"], alone[entry][t],
                                       atol=BATCH_ACTION_TOL)
    assert batched.stats()["episodes_seen"] == 2 and batched.stats()["queries"] == 6
    # --batch-invariant: one sampler call per entry, each answer the unbatched one bit for bit.
    invariant = DPPolicy(argparse.Namespace(**{**vars(args), "batch_invariant": True}))
    for t, (x, y) in enumerate(zip(a, b)):
        for entry, reply in enumerate(invariant.infer_batch([x, y])):
            assert np.array_equal(reply["actions"], alone[entry][t])
    # Entry 1 of the second batch used entry 1's first frame, not entry 0's.
    assert not np.allclose(alone[0][1], alone[1][1], atol=1e-3)
