"""Trains a small convolutional behaviour-cloning policy, or a Diffusion Policy, from an
axisbench demonstration file.

    train_bc.py demos.hdf5 --out policy.pt [--cues NAME,...] [--cue] [--views front,wrist]
        [--image-size 96] [--chunk 1] [--epochs 10 | --steps N] [--snapshots K,...]
        [--batch-size 64] [--lr 1e-3] [--seed 0] [--shift 4] [--encoder spatial_softmax|pooled]
        [--ray-fusion embed|concat] [--cache DIR]
    train_bc.py demos.hdf5 --out dp.pt --policy dp [--encoder frozen:bc.pt] [--steps N]
        [--horizon 16] [--n-action-steps 8] [--down-dims 64,128,256] [--inference-steps 10] ...

Several demonstration files (of different tasks) train one multi-task BC model: their samples
mixed in every batch, each sample's task the index of its file's task instruction in the
checkpoint's config `prompts` (files of tasks with one instruction share it), which the server
reads from each observation's "prompt".

--policy dp trains axisbench.dp_model's Diffusion Policy with the same data loading, checkpoint
writing and facts (dp_model.py documents the network, the training and `--encoder
frozen:BC.pt`, whose BC checkpoint fixes the views, cues and image size); the checkpoint records
`policy` ("bc" or "dp") and `serve_policy.py --policy dp` serves it.

Reads every data/demo_k (inspect_demos documents the layout): the RGB of each view
in --views (front = obs/agentview_rgb, wrist = obs/eye_in_hand_rgb), with --cues each named
cue of each view (obs/<view>_<name>) as bc_model.py describes (image cues add 3 channels, an
overlay cue replaces the RGB, plucker rays go through their own encoder into a camera embedding,
or with --ray-fusion concat into the first convolution; the kind comes from the file's `cues`
attribute), --cue being --cues axis_cue. Every input is brought to --image-size²: rays
recorded at that size (plucker_64 with --image-size 64) are used as they are, rays of another
size (plucker at the camera's 256²) are resampled to it (bc_model.resize_rays: area averaging,
directions renormalised: the rays of the scaled camera within 1e-4 from 256² to 64²); and
the proprioception (obs/ee_pos, obs/ee_ori, obs/gripper_states); the target is the
demonstrated 7-D action, or with --chunk H the next H actions (the last one repeated past the
demonstration's end). The
network, preprocessing and checkpoint format live in axisbench.bc_model, which
`serve_policy.py --policy bc` uses too.

Training: MSE on normalised actions, AdamW with a cosine learning-rate decay over --steps
gradient steps (default --epochs passes over the samples, a fresh permutation each pass), random
image shifts of up to --shift pixels (the same shift for a view's RGB and its cues, gathered
from the uint8 arrays: augmented_views), data order and initialisation from --seed; --snapshots
also writes the weights after those steps (OUT_step<K>.pt). Two torch threads (this is meant for a small CPU). Prints a progress
line per epoch with the loss and, at the end, training samples per second.

The checkpoint (torch.save of a dict) holds the config (its `cues`: the names and kinds the
server needs in the observation), the weights, the action and state
normalisation statistics, training facts and a probe: two training inputs and the model's
outputs on them, so that a reloaded checkpoint can be checked to reproduce them exactly.
"""

import argparse
import hashlib
import json
import os
import pathlib
import time

import h5py
import numpy as np

from axisbench import bc_model, numerics  # bc_model pins the CPU kernels before torch loads
from axisbench import dp_model  # noqa: E402

import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402

DEMO_PREFIX = "demo_"
PROBE_SAMPLES = 2


def demo_names(data):
    names = [k for k in data if k.startswith(DEMO_PREFIX) and k[len(DEMO_PREFIX):].isdigit()]
    return sorted(names, key=lambda k: int(k[len(DEMO_PREFIX):]))


def recorded_cues(path, names):
    """[{name, kind}] of the named cues, their kinds from the file's `cues` attribute (files
    without it hold axis_cue only). SystemExit naming a cue the file does not list."""
    if not names:
        return []
    with h5py.File(path, "r") as f:
        text = f["data"].attrs.get("cues") if "data" in f else None
    if isinstance(text, bytes):
        text = text.decode("utf-8")
    listed = json.loads(text) if text is not None else [{"name": "axis_cue", "type": "axis"}]
    by_name = {c["name"]: c for c in listed}
    out = []
    for name in names:
        if name not in by_name:
            raise SystemExit(f"train_bc: {path}: cue '{name}' is not recorded (the file has "
                             f"{', '.join(by_name) or 'none'}; add it with axisbench cues)")
        out.append({"name": name, "kind": bc_model.cue_kind(by_name[name])})
    return out


def load_demos(path, config):
    """-> dict of arrays: views (list of (N, S, S, C) uint8), rays (list of (N, S, S, R) float32
    or None per view), state (N, 11) float32, actions (N, 7) float32, demo (N,) int (demo
    number), step (N,) int."""
    views = [[] for _ in config["views"]]
    rays = [[] for _ in config["views"]]
    state, actions, demo, step = [], [], [], []
    cues = bc_model.config_cues(config)
    with h5py.File(path, "r") as f:
        if "data" not in f:
            raise SystemExit(f"train_bc: {path}: no 'data' group")
        names = demo_names(f["data"])
        if not names:
            raise SystemExit(f"train_bc: {path}: no demonstrations")
        for d, name in enumerate(names):
            g = f["data"][name]
            obs = g["obs"]
            for i, view in enumerate(config["views"]):
                prefix = bc_model.VIEWS[view][0]
                rgb = obs[f"{prefix}_rgb"][()]
                arrays = {}
                for c in cues:
                    key = f"{prefix}_{c['name']}"
                    if key not in obs:
                        raise SystemExit(f"train_bc: {path}: data/{name}/obs/{key} missing")
                    arrays[c["name"]] = obs[key][()]
                stacked = [bc_model.stack_view(rgb[t], {k: a[t] for k, a in arrays.items()},
                                               config) for t in range(rgb.shape[0])]
                views[i].append(np.stack([im for im, _ in stacked]))
                if stacked and stacked[0][1] is not None:
                    rays[i].append(np.stack([r for _, r in stacked]))
            state.append(bc_model.state_features(obs["ee_pos"][()], obs["ee_ori"][()],
                                                 obs["gripper_states"][()]))
            a = np.asarray(g["actions"][()], dtype=np.float32)
            actions.append(a)
            demo.append(np.full(len(a), d))
            step.append(np.arange(len(a)))
    return {"views": [np.concatenate(v) for v in views],
            "rays": [np.concatenate(r) if r else None for r in rays],
            "state": np.concatenate(state),
            "actions": np.concatenate(actions), "demo": np.concatenate(demo),
            "step": np.concatenate(step), "demos": len(names)}


def load_demos_cached(path, config, cache_dir):
    """load_demos, kept in cache_dir as .npz keyed by the file's identity and the config's
    preprocessing keys (views, cue, image size): the seeds of an experiment read it once."""
    if cache_dir is None:
        return load_demos(path, config)
    st = os.stat(path)
    key = json.dumps([os.path.abspath(path), st.st_size, st.st_mtime_ns, config["views"],
                      bc_model.config_cues(config), config["image_size"]])
    cache = pathlib.Path(cache_dir) / (hashlib.sha1(key.encode()).hexdigest()[:16] + ".npz")
    if cache.exists():
        z = np.load(cache)
        n_views = len(config["views"])
        return {"views": [z[f"view{i}"] for i in range(n_views)],
                "rays": [z[f"rays{i}"] if f"rays{i}" in z else None for i in range(n_views)],
                "state": z["state"], "actions": z["actions"], "demo": z["demo"],
                "step": z["step"], "demos": int(z["demos"])}
    data = load_demos(path, config)
    cache.parent.mkdir(parents=True, exist_ok=True)
    tmp = cache.with_suffix(".tmp.npz")
    np.savez(tmp, state=data["state"], actions=data["actions"], demo=data["demo"],
             step=data["step"], demos=data["demos"],
             **{f"view{i}": v for i, v in enumerate(data["views"])},
             **{f"rays{i}": r for i, r in enumerate(data["rays"]) if r is not None})
    tmp.replace(cache)
    return data


def demo_prompt(path) -> str:
    """The instruction of the task a demonstration file was recorded on (its env_args)."""
    with h5py.File(path, "r") as f:
        text = f["data"].attrs.get("env_args") if "data" in f else None
    if isinstance(text, bytes):
        text = text.decode("utf-8")
    try:
        return json.loads(text)["task"]["instruction"]
    except (TypeError, KeyError, ValueError):
        raise SystemExit(f"train_bc: {path}: no task instruction in data.attrs['env_args'] "
                         f"(a multi-task model needs each file's prompt)")


def load_training_data(paths, config, cache_dir):
    """load_demos_cached of one file; of several (a multi-task config, "prompts"), their arrays
    concatenated in the given order, demonstrations numbered on across files, and `task` (N,)
    int64: each sample's index in config["prompts"] (files of tasks with one prompt share it)."""
    parts = [load_demos_cached(p, config, cache_dir) for p in paths]
    if not config.get("prompts"):
        return parts[0]
    offset, demo, task = 0, [], []
    for path, part in zip(paths, parts):
        demo.append(part["demo"] + offset)
        offset += part["demos"]
        index = config["prompts"].index(demo_prompt(path))
        task.append(np.full(len(part["actions"]), index, dtype=np.int64))
    n_views = len(config["views"])
    return {"views": [np.concatenate([p["views"][i] for p in parts]) for i in range(n_views)],
            "rays": [None if parts[0]["rays"][i] is None else
                     np.concatenate([p["rays"][i] for p in parts]) for i in range(n_views)],
            "state": np.concatenate([p["state"] for p in parts]),
            "actions": np.concatenate([p["actions"] for p in parts]),
            "demo": np.concatenate(demo), "step": np.concatenate([p["step"] for p in parts]),
            "demos": offset, "task": np.concatenate(task)}


def chunk_targets(actions, demo, step, chunk):
    """(N, chunk, 7): actions t .. t+chunk-1 of the same demonstration, the last one repeated."""
    n = len(actions)
    idx = np.arange(n)[:, None] + np.arange(chunk)[None, :]
    idx = np.minimum(idx, n - 1)
    same = demo[idx] == demo[:, None]
    # Past a demonstration's end, repeat its last action: walk back to the last valid index.
    last = np.array([np.max(np.nonzero(demo == d)[0]) for d in range(demo.max() + 1)])
    idx = np.where(same, idx, last[demo][:, None])
    return actions[idx]


def normalisation(data):
    a, s = data["actions"], data["state"]
    return {"action_mean": a.mean(0), "action_std": np.maximum(a.std(0), bc_model.ACTION_STD_FLOOR),
            "state_mean": s.mean(0), "state_std": np.maximum(s.std(0), bc_model.STATE_STD_FLOOR)}


def random_shift(x: torch.Tensor, pad: int, generator: torch.Generator) -> torch.Tensor:
    """Each image of (N, C, S, S) shifted by a random integer offset in [-pad, pad] pixels,
    edges replicated (DrQ's augmentation). The definition, one sample at a time: training uses
    augmented_views, which gives the same tensors from the same generator state."""
    if pad <= 0:
        return x
    n, _, h, w = x.shape
    padded = F.pad(x, (pad, pad, pad, pad), mode="replicate")
    offsets = torch.randint(0, 2 * pad + 1, (n, 2), generator=generator)
    return torch.stack([padded[i, :, oy:oy + h, ox:ox + w]
                        for i, (oy, ox) in enumerate(offsets.tolist())])


def augmented_views(data, idx, pad: int, generator: torch.Generator) -> list:
    """The network's inputs for samples `idx` of `data` (load_demos's arrays): per view a
    (len(idx), C [+ R], S, S) float32 tensor, images in [0, 1] then rays, each sample shifted
    as random_shift shifts it (one offset draw per view, in view order), bit for bit.

    The crop is taken from the uint8 images (a quarter of the float bytes), edge-padded as a
    batch and cut one view of the padded array per sample; only the crop is converted to float.
    (A single fancy index over samples, rows and columns is exact too, but twice as slow as
    per-sample slicing here: scripts/bench_train.py.)"""
    if pad <= 0:
        return [bc_model.images_to_tensor(v[idx], None if r is None else r[idx])
                for v, r in zip(data["views"], data["rays"])]
    out = []
    for v, r in zip(data["views"], data["rays"]):
        h, w = v.shape[1], v.shape[2]
        offsets = torch.randint(0, 2 * pad + 1, (len(idx), 2), generator=generator).tolist()

        def crops(a):
            padded = np.pad(a[idx], ((0, 0), (pad, pad), (pad, pad), (0, 0)), mode="edge")
            cut = np.stack([padded[i, oy:oy + h, ox:ox + w] for i, (oy, ox) in enumerate(offsets)])
            return torch.from_numpy(cut).permute(0, 3, 1, 2).contiguous()

        x = crops(v).float().div_(255.0)
        if r is not None:
            x = torch.cat([x, crops(r)], dim=1)
        out.append(x)
    return out


def facts_path(checkpoint) -> pathlib.Path:
    """Where train_bc writes the training facts of `checkpoint` as JSON: model.pt -> model.json."""
    return pathlib.Path(checkpoint).with_suffix(".json")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("demos", nargs="+",
                   help="axisbench HDF5 demonstration file; several (of different tasks) train "
                        "one multi-task model that reads the prompt (bc only)")
    p.add_argument("--out", required=True, help="checkpoint to write (.pt)")
    p.add_argument("--views", default="front,wrist",
                   help="comma-separated views: front, wrist (default both)")
    p.add_argument("--cues", default="",
                   help="recorded cues stacked with each view, NAME[,NAME...] (e.g. "
                        "axis_cue,plucker; an overlay cue such as axis_overlay replaces the RGB)")
    p.add_argument("--cue", action="store_true", help="the same as --cues axis_cue")
    p.add_argument("--image-size", type=int, default=96, help="images resized to this square")
    p.add_argument("--chunk", type=int, default=1, help="actions predicted per query (H)")
    p.add_argument("--channels", default="16,32,32,32", help="the four convolutions' widths")
    p.add_argument("--hidden", type=int, default=256, help="MLP width")
    p.add_argument("--policy", choices=("bc", "dp"), default="bc",
                   help="bc: the behaviour-cloning CNN; dp: Diffusion Policy (dp_model.py)")
    p.add_argument("--encoder", default="spatial_softmax",
                   help="image encoder: spatial_softmax (keypoints) or pooled (global average "
                        "pooling); dp also frozen:BC.pt (that BC checkpoint's encoders, frozen, "
                        "their features cached per frame)")
    p.add_argument("--ray-fusion", choices=bc_model.RAY_FUSIONS, default="embed",
                   help="rays cues: their own encoder pooled into a camera embedding (embed), or "
                        "stacked into the first convolution with the RGB (concat, the old way)")
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--lr", type=float, default=None, help="default 1e-3 (bc), 1e-4 (dp)")
    p.add_argument("--weight-decay", type=float, default=None, help="default 1e-4 (bc), 1e-6 (dp)")
    p.add_argument("--steps", type=int, default=None,
                   help="gradient steps (default: --epochs passes over the samples)")
    p.add_argument("--snapshots", default="", metavar="K[,K...]",
                   help="also write the weights (a dp's EMA weights) after each of these steps, "
                        "as OUT_step<K>.pt: one run's learning curve, the learning rate on the "
                        "schedule of all the steps")
    dp = p.add_argument_group("Diffusion Policy (--policy dp)")
    dp.add_argument("--warmup", type=int, default=500,
                    help="learning-rate warm-up steps (at most a tenth of --steps)")
    dp.add_argument("--horizon", type=int, default=None, help="actions predicted (16)")
    dp.add_argument("--n-action-steps", type=int, default=None,
                    help="actions executed of each prediction: the reply's chunk (8)")
    dp.add_argument("--obs-stride", type=int, default=None,
                    help="steps between the two observed frames (default --n-action-steps: "
                         "the server sees one observation per executed chunk)")
    dp.add_argument("--down-dims", default=None, help="the U-Net's widths (32,64,128)")
    dp.add_argument("--train-timesteps", type=int, default=None, help="DDPM steps (100)")
    dp.add_argument("--inference-steps", type=int, default=None, help="DDIM steps (10)")
    p.add_argument("--shift", type=int, default=4, help="random image shift, pixels (0: none)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2, help="torch threads")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="keep the preprocessed dataset here (.npz) for later runs")
    args = p.parse_args(argv)
    if args.lr is None:
        args.lr = 1e-4 if args.policy == "dp" else 1e-3
    if args.weight_decay is None:
        args.weight_decay = 1e-6 if args.policy == "dp" else 1e-4
    if args.policy == "dp" and args.chunk != 1:
        p.error("--chunk: a dp predicts --horizon actions and replies with --n-action-steps")
    if args.steps is not None and args.steps < 1:
        p.error("--steps must be at least 1")
    try:
        args.snapshots = sorted({int(k) for k in args.snapshots.split(",") if k})
    except ValueError:
        p.error(f"--snapshots {args.snapshots!r}: comma-separated step counts")
    if args.snapshots and (args.snapshots[0] < 1 or
                           (args.steps is not None and args.snapshots[-1] >= args.steps)):
        p.error("--snapshots: step counts between 1 and --steps - 1")
    if args.down_dims is not None:
        args.down_dims = [int(c) for c in args.down_dims.split(",")]
    args.encoder_source = None
    if args.encoder.startswith("frozen:"):
        if args.policy != "dp":
            p.error("--encoder frozen:BC.pt is for --policy dp")
        source = args.encoder[len("frozen:"):]
        if not os.path.exists(source):
            p.error(f"--encoder {args.encoder}: no such file")
        try:
            args.encoder_source, image_config = dp_model.frozen_encoder_source(source)
        except ValueError as e:
            p.error(str(e))
        args.encoder_path = os.path.abspath(source)
        # The BC checkpoint fixes what the encoders see; options that disagree are refused.
        given = {"views": args.views.split(","), "image_size": args.image_size,
                 "channels": [int(c) for c in args.channels.split(",")]}
        defaults = {"views": p.get_default("views").split(","),
                    "image_size": p.get_default("image_size"),
                    "channels": [int(c) for c in p.get_default("channels").split(",")]}
        for k, v in given.items():
            if v != defaults[k] and v != image_config[k]:
                p.error(f"--{k.replace('_', '-')}: {v} disagrees with the frozen encoder's "
                        f"{image_config[k]} ({source})")
        if args.cues or args.cue:
            names = [c for c in args.cues.split(",") if c] + (["axis_cue"] if args.cue else [])
            if sorted(set(names)) != sorted(c["name"] for c in image_config["cues"]):
                p.error(f"--cues: {','.join(names)} disagrees with the frozen encoder's "
                        f"{','.join(c['name'] for c in image_config['cues']) or 'none'}")
        args.views = ",".join(image_config["views"])
        args.image_size = image_config["image_size"]
        args.channels = ",".join(map(str, image_config["channels"]))
        args.cues = ",".join(c["name"] for c in image_config["cues"])
        args.cue = False
        args.encoder = image_config["encoder"]
        if "ray_fusion" in image_config:
            args.ray_fusion = image_config["ray_fusion"]
    elif args.encoder not in bc_model.ENCODERS:
        p.error(f"--encoder {args.encoder!r}: expected one of {', '.join(bc_model.ENCODERS)}"
                f" or frozen:BC.pt")
    views = [v for v in args.views.split(",") if v]
    if not views or any(v not in bc_model.VIEWS for v in views) or len(set(views)) != len(views):
        p.error(f"--views: a comma-separated subset of {', '.join(bc_model.VIEWS)}")
    if args.image_size < 8:
        p.error("--image-size must be at least 8")
    if args.chunk < 1 or args.epochs < 1 or args.batch_size < 1:
        p.error("--chunk, --epochs and --batch-size must be at least 1")
    channels = [int(c) for c in args.channels.split(",")]
    if len(channels) != 4 or min(channels) < 1:
        p.error("--channels: four positive integers")
    for path in args.demos:
        if not os.path.exists(path):
            p.error(f"{path}: no such file")
    if len(args.demos) > 1 and args.policy != "bc":
        p.error("several demonstration files (a multi-task model): for --policy bc")
    if len(set(map(os.path.abspath, args.demos))) != len(args.demos):
        p.error("a demonstration file given twice")
    names = [c for c in args.cues.split(",") if c]
    if args.cue and "axis_cue" not in names:
        names.insert(0, "axis_cue")
    if len(set(names)) != len(names):
        p.error(f"--cues: a name given twice in {args.cues}")
    cues = recorded_cues(args.demos[0], names)
    for path in args.demos[1:]:
        if recorded_cues(path, names) != cues:
            p.error(f"--cues: {path} records them as other kinds than {args.demos[0]}")
    try:
        bc_model.check_cues(cues)
    except ValueError as e:
        p.error(f"--cues: {e}")
    args.config = {"views": views, "cues": cues, "image_size": args.image_size,
                   "chunk": args.chunk, "channels": channels, "hidden": args.hidden,
                   "encoder": args.encoder}
    if bc_model.rays_channels(args.config):
        args.config["ray_fusion"] = args.ray_fusion
    if len(args.demos) > 1:
        args.config["prompts"] = sorted({demo_prompt(path) for path in args.demos})
    if args.policy == "dp":
        try:
            args.config = dp_model.config_from_args(args, args.config)
        except ValueError as e:
            p.error(str(e))
        args.config["encoder_mode"] = "frozen" if args.encoder_source else "end_to_end"
    return args


def train_bc(args, config, data, snapshot=None):
    """Trains the BC network on `data` -> (checkpoint dict, facts dict): args.steps gradient
    steps (default args.epochs passes over the samples), a fresh permutation of the samples at
    each pass. After each step k in args.snapshots, snapshot(k, checkpoint dict, facts dict) gets
    the weights of that moment (the learning rate still on the schedule of all the steps)."""
    n = len(data["actions"])
    stats = normalisation(data)
    targets = chunk_targets(data["actions"], data["demo"], data["step"], config["chunk"])
    targets = (targets - stats["action_mean"]) / stats["action_std"]
    state = (data["state"] - stats["state_mean"]) / stats["state_std"]
    targets_t = torch.from_numpy(targets.astype(np.float32))
    state_t = torch.from_numpy(state.astype(np.float32))
    task_t = torch.from_numpy(data["task"]) if "task" in data else None

    model = bc_model.BCNet(config)
    params = sum(p.numel() for p in model.parameters())
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=args.weight_decay)
    steps_per_epoch = (n + args.batch_size - 1) // args.batch_size
    steps = args.steps if args.steps is not None else args.epochs * steps_per_epoch
    epochs = (steps + steps_per_epoch - 1) // steps_per_epoch
    snapshots = set(args.snapshots or [])
    if snapshots and max(snapshots) >= steps:
        raise SystemExit(f"train_bc: --snapshots {max(snapshots)}: not below the {steps} "
                         f"training steps")
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=steps)
    order_rng = np.random.default_rng(args.seed)
    aug = torch.Generator().manual_seed(args.seed)

    def finish(k):
        """The checkpoint and facts of the weights after k steps."""
        train_s = time.monotonic() - train_start
        model.eval()
        probe_idx = np.arange(min(PROBE_SAMPLES, n))
        if task_t is not None:  # the first sample of each task, two tasks at least
            probe_idx = np.unique(data["task"], return_index=True)[1]
        probe_views = [v[probe_idx] for v in data["views"]]
        probe_rays = [None if r is None else r[probe_idx] for r in data["rays"]]
        probe_state = data["state"][probe_idx]
        probe_task = None if task_t is None else data["task"][probe_idx]
        probe = {"views": probe_views, "rays": probe_rays, "state": probe_state,
                 "actions": bc_model.predict(model, stats, probe_views, probe_state, probe_rays,
                                             probe_task)}
        if probe_task is not None:
            probe["task"] = probe_task
        facts = {"epochs": k // steps_per_epoch if k % steps_per_epoch == 0 else
                 k / steps_per_epoch, "steps": k, "scheduled_steps": steps,
                 "final_loss": loss_value, "train_s": train_s,
                 "samples_per_s": seen / train_s, "parameters": params}
        ckpt = bc_model.make_checkpoint(model, stats, {"probe": probe})
        model.train()
        return ckpt, facts

    train_start = time.monotonic()
    loss_value = float("nan")
    seen = 0
    model.train()
    for k in range(steps):
        b = k % steps_per_epoch
        if b == 0:
            order = order_rng.permutation(n)
            total, count = 0.0, 0
            epoch_start = time.monotonic()
        idx = np.sort(order[b * args.batch_size:(b + 1) * args.batch_size])
        views = augmented_views(data, idx, args.shift, aug)
        pred = model(views, state_t[idx], None if task_t is None else task_t[idx])
        loss = F.mse_loss(pred, targets_t[idx])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        total += loss.item() * len(idx)
        count += len(idx)
        seen += len(idx)
        if b == steps_per_epoch - 1 or k == steps - 1:
            loss_value = total / count
            rate = count / (time.monotonic() - epoch_start)
            print(f"train_bc: epoch {k // steps_per_epoch + 1}/{epochs} loss {loss_value:.4f} "
                  f"lr {sched.get_last_lr()[0]:.2e} {rate:.0f} samples/s", flush=True)
        if k + 1 in snapshots and snapshot is not None:
            loss_value = total / count
            snapshot(k + 1, *finish(k + 1))
    return finish(steps)


def main(argv=None):
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    config = args.config

    t0 = time.monotonic()
    data = load_training_data(args.demos, config, args.cache)
    n = len(data["actions"])
    load_s = time.monotonic() - t0
    cue_names = ",".join(c["name"] for c in config["cues"])
    tasks = (f" of {len(config['prompts'])} tasks ({len(args.demos)} files)"
             if config.get("prompts") else "")
    print(f"train_bc: {args.policy}: {data['demos']} demos{tasks}, {n} samples, views "
          f"{','.join(config['views'])}{' + cues ' + cue_names if cue_names else ''}, "
          f"{config['image_size']}px, {config['encoder']} encoder"
          f"{' (frozen: ' + args.encoder_path + ')' if args.encoder_source else ''}, loaded in "
          f"{load_s:.1f} s", flush=True)

    def provenance(facts):
        info = {"policy": args.policy,
                "demos_file": (os.path.abspath(args.demos[0]) if len(args.demos) == 1
                               else [os.path.abspath(d) for d in args.demos]),
                "demos": data["demos"], "samples": n, "batch_size": args.batch_size,
                "lr": args.lr, "weight_decay": args.weight_decay, "shift": args.shift,
                "seed": args.seed, **facts,
                "torch": torch.__version__, "threads": args.threads,
                "numerics": numerics.provenance()}
        if args.encoder_source:
            info["encoder_source"] = args.encoder_path
        return info

    def write(out, ckpt, facts):
        if args.encoder_source:
            ckpt["encoder_source"] = {"checkpoint": args.encoder_path,
                                      "train": args.encoder_source.get("train", {})}
        ckpt["train"] = provenance(facts)
        write_checkpoint(out, ckpt)
        return ckpt["train"]

    out = pathlib.Path(args.out)
    if args.policy == "dp":
        if args.steps is None:
            args.steps = args.epochs * ((n + args.batch_size - 1) // args.batch_size)
        ckpt, facts = dp_model.train(
            args, config, data, augmented_views, chunk_targets,
            log=lambda line: print(line, flush=True),
            snapshot=lambda k, c, f: write(snapshot_path(out, k), c, f))
    else:
        ckpt, facts = train_bc(args, config, data,
                               snapshot=lambda k, c, f: write(snapshot_path(out, k), c, f))
    train_info = write(out, ckpt, facts)
    length = (f"{train_info['steps']} steps" if args.policy == "dp" or args.steps is not None
              else f"{args.epochs} epochs")
    print(f"train_bc: {train_info['parameters']} parameters, {length} in "
          f"{train_info['train_s']:.1f} s, {train_info['samples_per_s']:.0f} training samples/s, "
          f"final loss {train_info['final_loss']:.4f} -> {out}", flush=True)


def snapshot_path(out, step) -> pathlib.Path:
    """Where --snapshots K writes the checkpoint of step K: model.pt -> model_step1000.pt."""
    out = pathlib.Path(out)
    return out.with_name(f"{out.stem}_step{step}{out.suffix}")


def write_checkpoint(out, ckpt):
    """torch.save of ckpt at `out` and its "train" facts as JSON beside it (facts_path), each
    written under a temporary name first."""
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    torch.save(ckpt, str(tmp))
    tmp.replace(out)
    # The same facts as JSON beside the checkpoint, for tools without torch (the study runner).
    facts = {k: v for k, v in ckpt["train"].items() if k != "demos_file"}
    tmp = facts_path(out).with_name(facts_path(out).name + ".tmp")
    tmp.write_text(json.dumps(facts, indent=1) + "\n")
    tmp.replace(facts_path(out))


if __name__ == "__main__":
    main()
