"""The behaviour-cloning policy that train_bc trains and `serve_policy.py --policy bc`
serves: one module for the network, the input preprocessing and the checkpoint format, so that
training and serving cannot drift apart.

Inputs, per enabled view (front = HDF5 `obs/agentview_*` = `observation/image*`, wrist =
`obs/eye_in_hand_*` = `observation/wrist_image*`): the RGB image, resized to image_size²
(cv2.INTER_AREA), and each of the config's cues (HDF5 `obs/<view>_<name>`, observation
`<image key>_<name>`) stacked channel-wise after it, by kind: an image cue adds its 3 uint8
channels; an overlay cue (AxisGuide drawn onto the RGB) replaces the RGB instead of adding
channels; a rays cue (plucker, float32 h×w×6: ray direction and moment in the base frame, at
the view's size or its own, e.g. plucker_64) is taken as it is when recorded at image_size², else
resampled to it (resize_rays: the same area averaging, the directions renormalised), not scaled.
Image cues widen the first convolution. Rays enter by config `ray_fusion`: `embed` (what
train_bc.py writes) averages them over a RAY_GRID x RAY_GRID grid of image blocks (a pinhole
camera's rays are a smooth field: the coarse grid still fixes its pose and intrinsics) and maps
that through their own MLP (two linear layers, RAY_EMBED wide, ReLU) to a camera embedding that
joins the view's image features; `concat` (checkpoints without the key) stacks their 6 channels
into the first convolution with the RGB. With `concat` the viewpoint study's ray models fitted
the demonstrations only once proprioception gave the direction away, most likely because the
smooth, camera-wide channels swamp the keypoint maps; with `embed` the image path is the RGB
baseline's, and the camera comes in as a pose-like vector the MLP combines with the keypoints.
Checkpoints of the first format (`cue`: true) read as cues [axis_cue]. Plus proprioception:
TCP position (3),
TCP orientation as the first two columns of its rotation matrix (6; the axis-angle itself
jumps between +pi and -pi about the same axis, the matrix does not) and the finger positions
(2). Output: a chunk of `chunk` 7-D actions, normalised by the training set's mean and std.

Network, per view: four 3x3/5x5 convolutions (stride 2, 1, 2, 1) with GroupNorm and ReLU, then
one of two encoders (config `encoder`): `spatial_softmax` (the default; the expected image
coordinates of each feature map: keypoints that locate things, as in Levine et al. 2016 and
robomimic) or `pooled` (global average pooling of the last feature maps, as the pooled
backbones of VLAs do: where things are survives only in what the features learned to encode).
The features of all views and the state go through the same two-layer MLP. A multi-task model
(config `prompts`, the task instructions it learned; train_bc.py given several files) also
embeds the observation's prompt: the embedding scales and shifts each normalised feature map of
the encoders (FiLM) and joins the MLP's input, so one encoder serves every task.

Runs with Debian's /usr/bin/python3 (python3-torch, python3-opencv, numpy).
"""

import cv2
import numpy as np

from axisbench import cue_format, numerics

torch = numerics.import_torch()  # the CPU kernels pinned first (numerics.py)
import torch.nn as nn  # noqa: E402
import torch.nn.functional as F  # noqa: E402

CHECKPOINT_FORMAT = "axisbench-bc-2"
READABLE_FORMATS = ("axisbench-bc-1", CHECKPOINT_FORMAT)  # bc-1: `cue` flag, no rays
ACTION_DIM = 7
STATE_DIM = 11  # position 3, rotation matrix columns 6, fingers 2

# view name -> (HDF5 obs prefix, observation key of the RGB image)
VIEWS = {
    "front": ("agentview", "observation/image"),
    "wrist": ("eye_in_hand", "observation/wrist_image"),
}
STATE_KEY = "observation/state"
CUE_KINDS = ("image", "overlay", "rays")
RAY_FUSIONS = ("embed", "concat")
RAY_EMBED = 32  # width of the rays' MLP and of the camera embedding (ray_fusion embed)
RAY_GRID = 4  # the rays averaged over RAY_GRID² image blocks before that MLP
TASK_EMBED = 32  # a multi-task model's task embedding (config "prompts")
PROMPT_KEY = "prompt"

DEFAULT_CONFIG = {
    "views": ["front", "wrist"],
    "cues": [],  # [{"name": ..., "kind": image|overlay|rays}]
    "image_size": 96,
    "chunk": 1,
    "channels": [16, 32, 32, 32],  # the four convolutions of each view's encoder
    "hidden": 256,
}

# Standard deviations below these are treated as these (constant dimensions, e.g. the rotation
# components of every expert action, would otherwise divide by zero).
ACTION_STD_FLOOR = 1e-3
STATE_STD_FLOOR = 1e-2


# ------------------------------------------------------------------------------------------
# preprocessing (numpy, shared by training and serving)


def resize_image(image: np.ndarray, size: int) -> np.ndarray:
    """(H, W, 3) uint8 -> (size, size, 3) uint8 by area averaging."""
    image = np.asarray(image, dtype=np.uint8)
    if image.shape[0] == size and image.shape[1] == size:
        return np.ascontiguousarray(image)
    return cv2.resize(image, (size, size), interpolation=cv2.INTER_AREA)


def axis_angle_to_matrix(aa: np.ndarray) -> np.ndarray:
    """(..., 3) axis-angle (rad) -> (..., 3, 3) rotation matrices (Rodrigues)."""
    aa = np.asarray(aa, dtype=np.float64)
    theta = np.linalg.norm(aa, axis=-1, keepdims=True)
    axis = np.where(theta > 1e-12, aa / np.maximum(theta, 1e-12), 0.0)
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    zero = np.zeros_like(x)
    k = np.stack([zero, -z, y, z, zero, -x, -y, x, zero], axis=-1).reshape(aa.shape[:-1] + (3, 3))
    s = np.sin(theta)[..., None]
    c = np.cos(theta)[..., None]
    eye = np.broadcast_to(np.eye(3), k.shape)
    return eye + s * k + (1.0 - c) * (k @ k)


def state_features(ee_pos, ee_ori, fingers) -> np.ndarray:
    """(N, 11) float32: position, rotation matrix columns x and y, finger positions."""
    ee_pos = np.asarray(ee_pos, dtype=np.float64).reshape(-1, 3)
    rot = axis_angle_to_matrix(np.asarray(ee_ori, dtype=np.float64).reshape(-1, 3))
    cols = np.concatenate([rot[:, :, 0], rot[:, :, 1]], axis=1)
    fingers = np.asarray(fingers, dtype=np.float64).reshape(-1, 2)
    return np.concatenate([ee_pos, cols, fingers], axis=1).astype(np.float32)


def cue_kind(cue_config: dict) -> str:
    """The input kind of a recorded cue (data's `cues` attribute entry): its format's kind, as
    the harness recorded it (cue_format.py)."""
    return cue_format.cue_format(cue_config)["kind"]


def config_cues(config) -> list:
    """[{name, kind}] of a config, the first checkpoint format's `cue` flag included."""
    if "cues" in config:
        return list(config["cues"])
    return [{"name": "axis_cue", "kind": "image"}] if config.get("cue") else []


def check_cues(cues):
    """Raises ValueError for an unknown kind, a repeated name or more than one overlay."""
    names = [c["name"] for c in cues]
    if len(set(names)) != len(names):
        raise ValueError(f"cues named twice: {names}")
    for c in cues:
        if c["kind"] not in CUE_KINDS:
            raise ValueError(f"cue {c['name']}: kind {c['kind']!r} is not one of {CUE_KINDS}")
    if sum(c["kind"] == "overlay" for c in cues) > 1:
        raise ValueError("at most one overlay cue: each replaces the RGB")


def ray_fusion(config) -> str:
    """How the config's rays enter the network; `concat` for checkpoints written before the key
    existed."""
    fusion = config.get("ray_fusion", "concat")
    if fusion not in RAY_FUSIONS:
        raise ValueError(f"ray_fusion {fusion!r}: expected one of {', '.join(RAY_FUSIONS)}")
    return fusion


def rays_channels(config) -> int:
    return sum(6 for c in config_cues(config) if c["kind"] == "rays")


def view_channels(config) -> int:
    """Input channels of a view's first convolution."""
    images = 3 + sum(3 for c in config_cues(config) if c["kind"] == "image")
    return images + (rays_channels(config) if ray_fusion(config) == "concat" else 0)


def resize_rays(rays: np.ndarray, size: int) -> np.ndarray:
    """(H, W, 6) float32 [d, m] -> (size, size, 6) float32: the rays of the pixel centres of a
    size x size grid over the same image. A cue recorded at that size (plucker_64 at
    image_size 64) is used as it is. Otherwise the six channels are resampled by area averaging
    (cv2.INTER_AREA: exact area weights when shrinking, linear interpolation when enlarging; both
    pixel-centre aligned like the harness's cameras) and divided by the length of the averaged
    direction: d is a unit vector again, and as m = c x d is linear in d with one camera centre
    c, the averaged moment divided by the same length is c x d exactly. What is left is the
    direction of an average of neighbouring rays instead of the ray through the new pixel
    centre: below 1e-4 from 256 to 64 px, 1e-3 to 24 px (tests/python/test_bc.py)."""
    rays = np.asarray(rays, dtype=np.float32)
    if rays.ndim != 3 or rays.shape[2] != 6:
        raise ValueError(f"a rays cue must be (H, W, 6) float32, got shape {rays.shape}")
    if rays.shape[0] == size and rays.shape[1] == size:
        return np.ascontiguousarray(rays)
    halves = [cv2.resize(np.ascontiguousarray(rays[..., i:i + 3]), (size, size),
                         interpolation=cv2.INTER_AREA) for i in (0, 3)]
    out = np.concatenate(halves, axis=-1)
    norm = np.linalg.norm(out[..., :3], axis=-1, keepdims=True)
    return (out / np.maximum(norm, 1e-12)).astype(np.float32)


def stack_view(rgb: np.ndarray, cues: dict, config):
    """One view's network input from full-size arrays: (images, rays): images (size, size, C)
    uint8 (the RGB or the overlay cue, then each image cue), rays (size, size, 6k) float32 or
    None. `cues` maps each of the config's cue names to its array."""
    size = config["image_size"]
    specs = config_cues(config)
    base = rgb
    for c in specs:
        if c["kind"] == "overlay":
            base = cues[c["name"]]
    parts = [resize_image(base, size)]
    parts += [resize_image(cues[c["name"]], size) for c in specs if c["kind"] == "image"]
    rays = [resize_rays(cues[c["name"]], size) for c in specs if c["kind"] == "rays"]
    return np.concatenate(parts, axis=-1), (np.concatenate(rays, axis=-1) if rays else None)


def observation_keys(config) -> list:
    """The observation keys observation_inputs reads for `config`, in its order: each view's RGB
    key and that view's cue keys, then STATE_KEY (what a server of the config advertises as
    its metadata's "observation_keys"); a multi-task config's PROMPT_KEY last."""
    keys = []
    for view in config["views"]:
        key = VIEWS[view][1]
        keys += [key] + [f"{key}_{c['name']}" for c in config_cues(config)]
    return keys + [STATE_KEY] + ([PROMPT_KEY] if config.get("prompts") else [])


def observation_inputs(obs: dict, config, policy="bc"):
    """A policy observation (serve_policy's decoded msgpack map) -> (views, rays, state): views
    a list of (1, size, size, C) uint8 arrays in config["views"] order, rays a list of
    (1, size, size, 6k) float32 arrays (or None where the config has no rays cue), state (1, 11)
    float32. A missing key raises KeyError naming it (and `policy`, the one that needs it)."""
    views, rays = [], []
    for view in config["views"]:
        key = VIEWS[view][1]
        if key not in obs:
            raise KeyError(f"{policy} policy needs {key} (view '{view}')")
        cues = {}
        for c in config_cues(config):
            cue_key = f"{key}_{c['name']}"
            if cue_key not in obs:
                raise KeyError(f"{policy} policy trained with cue '{c['name']}' needs {cue_key}, "
                               f"which the observation lacks (send it: axisbench eval --cues "
                               f"{','.join(x['name'] for x in config_cues(config))})")
            cues[c["name"]] = obs[cue_key]
        images, r = stack_view(obs[key], cues, config)
        views.append(images[None])
        rays.append(None if r is None else r[None])
    if STATE_KEY not in obs:
        raise KeyError(f"{policy} policy needs {STATE_KEY}")
    state = np.asarray(obs[STATE_KEY], dtype=np.float64).reshape(-1)
    if state.shape[0] < 8:
        raise ValueError(f"{STATE_KEY} has {state.shape[0]} entries, expected 8")
    return views, rays, state_features(state[0:3], state[3:6], state[6:8])


# ------------------------------------------------------------------------------------------
# network


class SpatialSoftmax(nn.Module):
    """(N, C, H, W) -> (N, 2C): the softmax-weighted mean x and y in [-1, 1] of each map."""

    def __init__(self, height: int, width: int):
        super().__init__()
        ys, xs = torch.meshgrid(torch.linspace(-1, 1, height), torch.linspace(-1, 1, width),
                                indexing="ij")
        self.register_buffer("pos", torch.stack([xs.reshape(-1), ys.reshape(-1)], dim=1))

    def forward(self, x):
        n, c, h, w = x.shape
        attention = F.softmax(x.reshape(n, c, h * w), dim=-1)
        return (attention @ self.pos).reshape(n, 2 * c)


ENCODERS = ("spatial_softmax", "pooled")


class ViewEncoder(nn.Module):
    """(N, in_channels + rays, S, S) -> (N, out_dim): the image features, then (with rays > 0,
    ray_fusion embed) the camera embedding of the last `rays` channels."""

    def __init__(self, in_channels: int, channels, image_size: int, encoder="spatial_softmax",
                 rays: int = 0):
        super().__init__()
        if encoder not in ENCODERS:
            raise ValueError(f"encoder {encoder!r}: expected one of {', '.join(ENCODERS)}")
        c1, c2, c3, c4 = channels
        layers = []
        for cin, cout, k, s in ((in_channels, c1, 5, 2), (c1, c2, 3, 1), (c2, c3, 3, 2),
                                (c3, c4, 3, 1)):
            layers += [nn.Conv2d(cin, cout, k, stride=s, padding=k // 2),
                       nn.GroupNorm(min(8, cout), cout), nn.ReLU(inplace=True)]
        if encoder == "spatial_softmax":
            self.conv = nn.Sequential(*layers[:-2])  # the keypoint maps: no norm, no ReLU
            side = (image_size + 1) // 2
            side = (side + 1) // 2
            self.keypoints = SpatialSoftmax(side, side)  # name kept: checkpoints' key
            self.out_dim = 2 * c4
        else:
            self.conv = nn.Sequential(*layers)
            self.pool = nn.AdaptiveAvgPool2d(1)
            self.out_dim = c4
        self.encoder = encoder
        self.rays = rays
        if rays:
            # Pooled first, then linear layers: a per-pixel MLP (1x1 convolutions) costs ten times
            # the image path on a CPU, and torch's 1x1 convolution sums in an order that depends
            # on the thread count (a checkpoint served with one thread would not reproduce its
            # training probe exactly); pooling and linear layers do not.
            self.ray_mlp = nn.Sequential(nn.Linear(rays * RAY_GRID * RAY_GRID, RAY_EMBED),
                                         nn.ReLU(inplace=True),
                                         nn.Linear(RAY_EMBED, RAY_EMBED), nn.ReLU(inplace=True))
            self.out_dim += RAY_EMBED

    def norm_channels(self):
        """The channels of each GroupNorm of the convolutions, in order (what FiLM modulates)."""
        return [m.num_channels for m in self.conv if isinstance(m, nn.GroupNorm)]

    def forward(self, x, film=None):
        """film: None, or (N, 2 * sum(norm_channels())): a scale and a shift for each normalised
        feature map, applied after its GroupNorm, x * (1 + scale) + shift (FiLM, zero: none)."""
        if self.rays:
            x, rays = x[:, :-self.rays].contiguous(), x[:, -self.rays:].contiguous()
        if film is None:
            x = self.conv(x)
        else:
            at = 0
            for m in self.conv:
                x = m(x)
                if isinstance(m, nn.GroupNorm):
                    c = m.num_channels
                    scale, shift = film[:, at:at + c], film[:, at + c:at + 2 * c]
                    x = x * (1 + scale[:, :, None, None]) + shift[:, :, None, None]
                    at += 2 * c
        x = self.keypoints(x) if self.encoder == "spatial_softmax" else self.pool(x).flatten(1)
        if self.rays:
            grid = F.adaptive_avg_pool2d(rays, RAY_GRID).flatten(1)
            x = torch.cat([x, self.ray_mlp(grid)], dim=1)
        return x


class BCNet(nn.Module):
    """views: list of (N, C, S, S) float tensors in [0, 1]; state: (N, 11) normalised; task:
    (N,) int64 indices into config["prompts"] for a multi-task model, else None.

    A multi-task model (config "prompts": the task instructions it was trained on) learns a
    TASK_EMBED-wide embedding per task, which modulates every normalised feature map of each
    view's encoder (FiLM: a per-channel scale and shift, from one linear layer per view,
    initialised to zero so training starts from the single-task network) and joins the head's
    input: the shared encoder's keypoints can follow the task's objects."""

    def __init__(self, config):
        super().__init__()
        self.config = dict(config)
        embedded = rays_channels(config) if ray_fusion(config) == "embed" else 0
        self.encoders = nn.ModuleList(
            ViewEncoder(view_channels(config), config["channels"], config["image_size"],
                        config.get("encoder", "spatial_softmax"), rays=embedded)
            for _ in config["views"])
        features = sum(e.out_dim for e in self.encoders) + STATE_DIM
        prompts = config.get("prompts")
        if prompts:
            self.task_embedding = nn.Embedding(len(prompts), TASK_EMBED)
            self.film = nn.ModuleList(nn.Linear(TASK_EMBED, 2 * sum(e.norm_channels()))
                                      for e in self.encoders)
            for f in self.film:
                nn.init.zeros_(f.weight)
                nn.init.zeros_(f.bias)
            features += TASK_EMBED
        hidden = config["hidden"]
        self.head = nn.Sequential(
            nn.Linear(features, hidden), nn.ReLU(inplace=True),
            nn.Linear(hidden, hidden), nn.ReLU(inplace=True),
            nn.Linear(hidden, config["chunk"] * ACTION_DIM))

    def forward(self, views, state, task=None):
        if not self.config.get("prompts"):
            feats = [enc(v) for enc, v in zip(self.encoders, views)]
            out = self.head(torch.cat(feats + [state], dim=1))
        else:
            if task is None:
                raise ValueError("a multi-task model needs each sample's task index")
            e = self.task_embedding(task)
            feats = [enc(v, film(e)) for enc, v, film in zip(self.encoders, views, self.film)]
            out = self.head(torch.cat(feats + [state, e], dim=1))
        return out.reshape(-1, self.config["chunk"], ACTION_DIM)


def prompt_index(config, prompt) -> int:
    """The task index of `prompt` in a multi-task config: ValueError naming the prompts it
    knows."""
    prompts = config["prompts"]
    if prompt not in prompts:
        raise ValueError(f"the multi-task bc policy was not trained on the prompt {prompt!r} "
                         f"(it knows {', '.join(repr(p) for p in prompts)})")
    return prompts.index(prompt)


def images_to_tensor(batch: np.ndarray, rays=None) -> torch.Tensor:
    """(N, S, S, C) uint8 [+ (N, S, S, R) float32 rays] -> (N, C [+ R], S, S) float32: the
    images in [0, 1], the rays as they are."""
    x = torch.from_numpy(np.ascontiguousarray(batch)).permute(0, 3, 1, 2).float().div_(255.0)
    if rays is None:
        return x
    r = torch.from_numpy(np.ascontiguousarray(rays, dtype=np.float32)).permute(0, 3, 1, 2)
    return torch.cat([x, r], dim=1)


# ------------------------------------------------------------------------------------------
# checkpoint


def make_checkpoint(model: BCNet, stats: dict, extra: dict) -> dict:
    return {"format": CHECKPOINT_FORMAT, "policy": "bc", "config": dict(model.config),
            "state_dict": model.state_dict(),
            "stats": {k: np.asarray(v, dtype=np.float32) for k, v in stats.items()}, **extra}


@torch.no_grad()
def predict(model: BCNet, stats: dict, views, state, rays=None, task=None) -> np.ndarray:
    """(N, chunk, 7) float32 actions in the harness's units from views (list of (N, S, S, C)
    uint8), their rays (list of (N, S, S, R) float32 or None; None: no rays) and state features
    (N, 11), un-normalised with `stats`; task: (N,) task indices of a multi-task model. The
    model must be in eval mode (the training script and Predictor both call this, so their
    outputs agree)."""
    state = (np.asarray(state, dtype=np.float32) - stats["state_mean"]) / stats["state_std"]
    rays = rays if rays is not None else [None] * len(views)
    out = model([images_to_tensor(v, r) for v, r in zip(views, rays)],
                torch.from_numpy(state.astype(np.float32)),
                None if task is None else torch.as_tensor(np.asarray(task, dtype=np.int64)))
    actions = out.numpy() * stats["action_std"] + stats["action_mean"]
    return actions.astype(np.float32)


class Predictor:
    """A checkpoint loaded for inference: predict(views, state) -> (chunk, 7) float32 actions
    in the harness's units; infer(obs) does the same from a policy observation."""

    def __init__(self, path):
        ckpt = torch.load(str(path), map_location="cpu")
        if ckpt.get("policy", "bc") != "bc":
            raise ValueError(f"{path}: a {ckpt['policy']} checkpoint, not a bc one: serve it "
                             f"with --policy {ckpt['policy']}")
        if ckpt.get("format") not in READABLE_FORMATS:
            raise ValueError(f"{path}: not an {CHECKPOINT_FORMAT} checkpoint "
                             f"(format {ckpt.get('format')!r})")
        self.checkpoint = ckpt
        self.config = ckpt["config"]
        self.stats = {k: np.asarray(v, dtype=np.float32) for k, v in ckpt["stats"].items()}
        self.model = BCNet(self.config)
        self.model.load_state_dict(ckpt["state_dict"])
        self.model.eval()

    def predict(self, views, state, rays=None, task=None) -> np.ndarray:
        return predict(self.model, self.stats, views, state, rays, task)

    def task_of(self, obs: dict):
        """[index] of the observation's prompt for a multi-task model, else None."""
        if not self.config.get("prompts"):
            return None
        return [prompt_index(self.config, obs.get(PROMPT_KEY))]

    def infer(self, obs: dict) -> np.ndarray:
        views, rays, state = observation_inputs(obs, self.config)
        return self.predict(views, state, rays, self.task_of(obs))[0]

    def infer_batch(self, observations, one_pass=True) -> np.ndarray:
        """(N, chunk, 7) for N observations. one_pass: one forward pass for the batch (oneDNN
        may then sum in another order than for one observation: answers can differ from
        infer()'s in the last float32 bits); else one pass per observation, infer()'s answers
        bit for bit."""
        if not one_pass:
            return np.stack([self.infer(obs) for obs in observations])
        inputs = [observation_inputs(obs, self.config) for obs in observations]
        views = [np.concatenate([x[0][v] for x in inputs]) for v in range(len(inputs[0][0]))]
        rays = [None if inputs[0][1][v] is None else np.concatenate([x[1][v] for x in inputs])
                for v in range(len(inputs[0][1]))]
        state = np.concatenate([np.asarray(x[2], dtype=np.float32).reshape(1, -1) for x in inputs])
        tasks = [self.task_of(obs) for obs in observations]
        return self.predict(views, state, rays, None if tasks[0] is None else sum(tasks, []))
