"""Diffusion Policy (Chi et al. 2023, the CNN variant) for axisbench: the network, the noise
schedule, the DDIM sampler, its training loop (train_bc.py --policy dp calls train()) and the
checkpoint that `serve_policy.py --policy dp` serves. Written here in torch.

Observation and action. Each query sees an observation horizon of `obs_horizon` (2) frames: the
current observation and the one `obs_stride` control steps before it (the harness sends one
observation per query and executes the first `n_action_steps` (8) actions of the reply before
it asks again, so the server's previous observation is `n_action_steps` steps old; training
pairs frames exactly that far apart; on an episode's first query the current frame is repeated,
and in training a frame fewer than `obs_stride` steps into its demonstration is paired with the
demonstration's first). Per frame: each view's image features from
bc_model.ViewEncoder (the BC network's encoder: cues as extra first-convolution channels, rays
through the ray encoder, exactly as BC) and the proprioception (bc_model.state_features: TCP
position, two rotation-matrix columns, fingers), normalised to [-1, 1]. The network predicts
`horizon` (16) actions from the current step on; the server replies with the first
`n_action_steps` as an (8, 7) chunk. Actions are normalised to [-1, 1] per dimension from the
dataset's minimum and maximum (stored in the checkpoint; a dimension whose range is below
RANGE_FLOOR, such as the expert's rotation increments, maps to 0).

Network: a 1-D temporal convolutional U-Net over the action sequence (channels `down_dims`,
each level two residual blocks of Conv1d-GroupNorm-Mish, stride-2 down- and transposed-conv
up-sampling, skip connections), every residual block conditioned by FiLM (a per-channel scale
and bias) on the diffusion step's sinusoidal embedding and the observation features of both
frames. The widths default to (32, 64, 128), an eighth of Chi et al.'s (256, 512,
1024): on this 2-core CPU one training step at batch 64 cost 0.18 s at (32, 64, 128) and 0.47 s
at (64, 128, 256) (one thread, the machine under load), and a query's ten U-Net passes 9 and 23
ms.

Diffusion: DDPM training with `train_timesteps` (100) steps of the squared-cosine schedule
(Nichol and Dhariwal 2021, betas capped at 0.999), the network predicting the noise; EMA of the
weights (warm-up power 0.75, at most EMA_MAX_DECAY), which is what the checkpoint serves. At
inference a deterministic DDIM sampler (eta 0) over `inference_steps` (10) evenly spaced steps,
the predicted clean sample clipped to [-1, 1], from an initial noise drawn from a generator
seeded by (`sample_seed`, the query's index in its episode): the same observation sequence gives
the same actions, whatever else the server is doing.

Encoder (config `encoder_mode`): `frozen` (train_bc.py --encoder frozen:BC.pt) takes the image
encoders of a trained BC checkpoint (views, cues, image size and channels come from it), freezes
them, computes every frame's features once and trains the U-Net on those cached features, so a
gradient step costs no convolution over an image (and sees no random image shift: the features
are of the unshifted frames). `end_to_end` trains fresh encoders with the U-Net, random shifts
included, as Chi et al. do. The spatial-softmax encoder is the one for this CPU: at 64 px its
four small convolutions cost a fraction of a GroupNorm ResNet-18 (which Chi et al. use on a GPU)
and the BC study already trained it for every variant.

Runs with Debian's /usr/bin/python3 (python3-torch, numpy).
"""

import copy
import math
import time

import numpy as np

from axisbench import bc_model, numerics

torch = numerics.import_torch()
import torch.nn as nn  # noqa: E402
import torch.nn.functional as F  # noqa: E402

CHECKPOINT_FORMAT = "axisbench-dp-1"
POLICY = "dp"
ACTION_DIM = bc_model.ACTION_DIM
STATE_DIM = bc_model.STATE_DIM
ENCODER_MODES = ("frozen", "end_to_end")
RANGE_FLOOR = 1e-4  # a normalised dimension whose max - min is below this maps to 0
EMA_POWER = 0.75
EMA_MAX_DECAY = 0.9999
COSINE_S = 0.008  # the squared-cosine schedule's offset (Nichol and Dhariwal)
BETA_MAX = 0.999
FEATURE_BATCH = 256  # frames per encoder call when caching features
NOISE_SEED_STRIDE = 1_000_003  # sample_seed * this + query index: one noise seed per query

DEFAULT_CONFIG = {
    "obs_horizon": 2,
    "horizon": 16,
    "n_action_steps": 8,
    "obs_stride": 8,
    "down_dims": [32, 64, 128],
    "kernel_size": 5,
    "n_groups": 8,
    "step_embed": 64,
    "train_timesteps": 100,
    "inference_steps": 10,
    "sample_seed": 0,
}


# ------------------------------------------------------------------------------------------
# the noise schedule and the sampler (no network inside: the tests drive them with closed forms)


def squared_cosine_betas(timesteps: int) -> torch.Tensor:
    """(T,) float64 betas of the squared-cosine schedule: alpha_bar(t) = f(t) / f(0) with
    f(t) = cos(((t / T) + s) / (1 + s) * pi / 2)^2, beta_t = 1 - alpha_bar(t+1) / alpha_bar(t),
    capped at BETA_MAX."""
    def f(t):
        return math.cos((t / timesteps + COSINE_S) / (1 + COSINE_S) * math.pi / 2) ** 2
    betas = [min(1 - f(i + 1) / f(i), BETA_MAX) for i in range(timesteps)]
    return torch.tensor(betas, dtype=torch.float64)


class Schedule:
    """The DDPM forward process of `timesteps` steps; alphas_bar[t] = prod_{i<=t} (1 - beta_i)."""

    def __init__(self, timesteps: int):
        self.timesteps = timesteps
        self.betas = squared_cosine_betas(timesteps)
        self.alphas_bar = torch.cumprod(1 - self.betas, dim=0)

    def q_sample(self, x0: torch.Tensor, t: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        """x_t = sqrt(alpha_bar_t) x0 + sqrt(1 - alpha_bar_t) noise, t (N,) integer steps."""
        ab = self.alphas_bar[t].to(x0.dtype).reshape(-1, *([1] * (x0.dim() - 1)))
        return ab.sqrt() * x0 + (1 - ab).sqrt() * noise

    def ddim_timesteps(self, steps: int) -> list:
        """The `steps` training steps DDIM visits, descending, evenly spaced from 0."""
        if not 1 <= steps <= self.timesteps:
            raise ValueError(f"inference_steps {steps}: expected 1 .. {self.timesteps}")
        ratio = self.timesteps // steps
        return [i * ratio for i in reversed(range(steps))]

    def ddim_sample(self, predict_noise, noise: torch.Tensor, steps: int,
                    clip: bool = True) -> torch.Tensor:
        """Deterministic DDIM (eta 0) from x_T = noise: at each visited step t, with
        eps = predict_noise(x_t, t), x0 = (x_t - sqrt(1 - ab_t) eps) / sqrt(ab_t) (clipped to
        [-1, 1] when `clip`), x_prev = sqrt(ab_prev) x0 + sqrt(1 - ab_prev) eps, ab_prev the
        next visited step's alpha_bar (1 after the last). predict_noise(x, t) gets t as an int."""
        x = noise
        visited = self.ddim_timesteps(steps)
        for i, t in enumerate(visited):
            eps = predict_noise(x, t)
            ab = self.alphas_bar[t].to(x.dtype)
            ab_prev = (self.alphas_bar[visited[i + 1]] if i + 1 < len(visited)
                       else torch.tensor(1.0, dtype=torch.float64)).to(x.dtype)
            x0 = (x - (1 - ab).sqrt() * eps) / ab.sqrt()
            if clip:
                x0 = x0.clamp(-1.0, 1.0)
            x = ab_prev.sqrt() * x0 + (1 - ab_prev).sqrt() * eps
        return x


# ------------------------------------------------------------------------------------------
# network


class SinusoidalEmbedding(nn.Module):
    def __init__(self, dim: int):
        super().__init__()
        self.dim = dim

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        half = self.dim // 2
        freq = torch.exp(torch.arange(half, dtype=torch.float32) *
                         (-math.log(10000.0) / (half - 1)))
        arg = t.float()[:, None] * freq[None, :]
        return torch.cat([arg.sin(), arg.cos()], dim=1)


class ConvBlock(nn.Module):
    """Conv1d (same length), GroupNorm, Mish."""

    def __init__(self, cin: int, cout: int, kernel: int, groups: int):
        super().__init__()
        self.block = nn.Sequential(nn.Conv1d(cin, cout, kernel, padding=kernel // 2),
                                   nn.GroupNorm(groups, cout), nn.Mish())

    def forward(self, x):
        return self.block(x)


class FiLMResidualBlock(nn.Module):
    """Two ConvBlocks; between them the features are scaled and shifted per channel by a linear
    map of the conditioning vector (FiLM); a 1x1 convolution matches the residual's width."""

    def __init__(self, cin: int, cout: int, cond_dim: int, kernel: int, groups: int):
        super().__init__()
        self.first = ConvBlock(cin, cout, kernel, groups)
        self.second = ConvBlock(cout, cout, kernel, groups)
        self.film = nn.Sequential(nn.Mish(), nn.Linear(cond_dim, 2 * cout))
        self.residual = nn.Conv1d(cin, cout, 1) if cin != cout else nn.Identity()
        self.cout = cout

    def forward(self, x, cond):
        h = self.first(x)
        scale, bias = self.film(cond).reshape(-1, 2, self.cout, 1).unbind(1)
        h = self.second(scale * h + bias)
        return h + self.residual(x)


class ConditionalUnet1D(nn.Module):
    """(N, horizon, action_dim) noisy actions, (N,) diffusion steps, (N, global_dim) observation
    features -> (N, horizon, action_dim) predicted noise."""

    def __init__(self, action_dim: int, global_dim: int, down_dims, kernel: int, groups: int,
                 step_embed: int):
        super().__init__()
        self.step_encoder = nn.Sequential(SinusoidalEmbedding(step_embed),
                                          nn.Linear(step_embed, 4 * step_embed), nn.Mish(),
                                          nn.Linear(4 * step_embed, step_embed))
        cond_dim = step_embed + global_dim
        dims = [action_dim] + list(down_dims)
        levels = list(zip(dims[:-1], dims[1:]))

        def block(a, b):
            return FiLMResidualBlock(a, b, cond_dim, kernel, groups)

        self.down = nn.ModuleList()
        for i, (a, b) in enumerate(levels):
            last = i == len(levels) - 1
            self.down.append(nn.ModuleList([
                block(a, b), block(b, b),
                nn.Conv1d(b, b, 3, stride=2, padding=1) if not last else nn.Identity()]))
        mid = dims[-1]
        self.mid = nn.ModuleList([block(mid, mid), block(mid, mid)])
        self.up = nn.ModuleList()
        for i, (a, b) in enumerate(reversed(levels[1:])):
            self.up.append(nn.ModuleList([
                block(2 * b, a), block(a, a), nn.ConvTranspose1d(a, a, 4, stride=2, padding=1)]))
        first = dims[1]
        self.final = nn.Sequential(ConvBlock(first, first, kernel, groups),
                                   nn.Conv1d(first, action_dim, 1))

    def forward(self, x, t, global_cond):
        x = x.transpose(1, 2)  # (N, action_dim, horizon): convolve over time
        cond = torch.cat([self.step_encoder(t), global_cond], dim=1)
        skips = []
        for res1, res2, down in self.down:
            x = res2(res1(x, cond), cond)
            skips.append(x)
            x = down(x)
        for res in self.mid:
            x = res(x, cond)
        for res1, res2, up in self.up:
            x = torch.cat([x, skips.pop()], dim=1)
            x = up(res2(res1(x, cond), cond))
        return self.final(x).transpose(1, 2)


def check_horizon(config):
    """The U-Net halves the horizon once per level but the last: it must divide evenly."""
    factor = 2 ** (len(config["down_dims"]) - 1)
    if config["horizon"] % factor:
        raise ValueError(f"horizon {config['horizon']} must be a multiple of {factor} "
                         f"(down_dims {config['down_dims']})")
    if not 1 <= config["n_action_steps"] <= config["horizon"]:
        raise ValueError(f"n_action_steps {config['n_action_steps']}: expected 1 .. horizon")
    if config["obs_horizon"] != 2:
        raise ValueError("obs_horizon: only 2 is supported (the current and the previous query)")


class DPNet(nn.Module):
    """The per-view image encoders (bc_model.ViewEncoder, the BC network's) and the U-Net."""

    def __init__(self, config):
        super().__init__()
        check_horizon(config)
        self.config = dict(config)
        embedded = (bc_model.rays_channels(config) if bc_model.ray_fusion(config) == "embed"
                    else 0)
        self.encoders = nn.ModuleList(
            bc_model.ViewEncoder(bc_model.view_channels(config), config["channels"],
                                 config["image_size"], config.get("encoder", "spatial_softmax"),
                                 rays=embedded)
            for _ in config["views"])
        self.frame_dim = sum(e.out_dim for e in self.encoders) + STATE_DIM
        self.unet = ConditionalUnet1D(ACTION_DIM, config["obs_horizon"] * self.frame_dim,
                                      config["down_dims"], config["kernel_size"],
                                      config["n_groups"], config["step_embed"])

    def image_features(self, views) -> torch.Tensor:
        """views: list of (N, C, S, S) float tensors (bc_model.images_to_tensor) -> (N, F)."""
        return torch.cat([enc(v) for enc, v in zip(self.encoders, views)], dim=1)

    def forward(self, noisy, t, cond):
        return self.unet(noisy, t, cond)


# ------------------------------------------------------------------------------------------
# normalisation


def range_stats(x: np.ndarray) -> tuple:
    """(mid, half) per column: x maps to (x - mid) / half in [-1, 1]."""
    lo, hi = x.min(0).astype(np.float64), x.max(0).astype(np.float64)
    half = np.maximum((hi - lo) / 2, RANGE_FLOOR / 2)
    return ((hi + lo) / 2).astype(np.float32), half.astype(np.float32)


def normalisation(data) -> dict:
    """The [-1, 1] ranges of actions and state, and where the demonstrations start: the mean
    TCP position of their first steps and the largest distance of one from it (m), by which the
    server tells a new episode."""
    am, ah = range_stats(data["actions"])
    sm, sh = range_stats(data["state"])
    starts = data["state"][data["step"] == 0, :3].astype(np.float64)
    start_tcp = starts.mean(0)
    spread = np.linalg.norm(starts - start_tcp, axis=1).max()
    return {"action_mid": am, "action_half": ah, "state_mid": sm, "state_half": sh,
            "start_tcp": start_tcp.astype(np.float32), "start_spread": np.float32(spread)}


def normalise_state(state, stats) -> np.ndarray:
    return ((np.asarray(state, dtype=np.float32) - stats["state_mid"]) /
            stats["state_half"]).astype(np.float32)


def previous_index(demo: np.ndarray, step: np.ndarray, stride: int) -> np.ndarray:
    """(N,) the sample `stride` steps before each sample in its demonstration, or the
    demonstration's first sample (samples are in demonstration, then step order)."""
    idx = np.arange(len(demo))
    back = np.minimum(step, stride)
    return idx - back


def conditioning(frame_prev: torch.Tensor, frame_cur: torch.Tensor) -> torch.Tensor:
    """The U-Net's global conditioning: both frames' [image features, normalised state]."""
    return torch.cat([frame_prev, frame_cur], dim=1)


# ------------------------------------------------------------------------------------------
# EMA


class EMA:
    """Exponential moving average of a module's parameters (buffers copied): decay at update k
    (from 0) is min(EMA_MAX_DECAY, 1 - (1 + k)^-EMA_POWER), the warm-up of Chi et al.'s EMA."""

    def __init__(self, model: nn.Module):
        self.model = copy.deepcopy(model).eval()
        for p in self.model.parameters():
            p.requires_grad_(False)
        self.updates = 0

    @torch.no_grad()
    def update(self, model: nn.Module):
        decay = min(EMA_MAX_DECAY, 1 - (1 + self.updates) ** -EMA_POWER)
        for e, p in zip(self.model.parameters(), model.parameters()):
            if p.requires_grad:
                e.lerp_(p, 1 - decay)  # exact where e == p (frozen weights stay bit for bit)
        for e, b in zip(self.model.buffers(), model.buffers()):
            e.copy_(b)
        self.updates += 1


# ------------------------------------------------------------------------------------------
# checkpoint and inference


def noise_generator(sample_seed: int, query: int) -> torch.Generator:
    return torch.Generator().manual_seed(sample_seed * NOISE_SEED_STRIDE + query)


@torch.no_grad()
def sample_actions(model: DPNet, schedule: Schedule, cond: torch.Tensor, queries,
                   stats: dict) -> np.ndarray:
    """(N, horizon, 7) float32 actions in the harness's units for conditioning (N, D); the
    initial noise of entry i from noise_generator(sample_seed, queries[i])."""
    c = model.config
    noise = torch.stack([torch.randn(c["horizon"], ACTION_DIM,
                                     generator=noise_generator(c["sample_seed"], int(q)))
                         for q in queries])
    out = schedule.ddim_sample(
        lambda x, t: model(x, torch.full((x.shape[0],), t, dtype=torch.long), cond),
        noise, c["inference_steps"])
    actions = out.numpy() * stats["action_half"] + stats["action_mid"]
    return actions.astype(np.float32)


@torch.no_grad()
def frame_features(model: DPNet, views, rays, state, stats) -> torch.Tensor:
    """(N, frame_dim): the views' image features and the normalised state of N frames (views a
    list of (N, S, S, C) uint8, rays a list of (N, S, S, R) float32 or None, state (N, 11))."""
    rays = rays if rays is not None else [None] * len(views)
    images = model.image_features([bc_model.images_to_tensor(v, r) for v, r in zip(views, rays)])
    return torch.cat([images, torch.from_numpy(normalise_state(state, stats))], dim=1)


def make_checkpoint(model: DPNet, stats: dict, extra: dict) -> dict:
    return {"format": CHECKPOINT_FORMAT, "policy": POLICY, "config": dict(model.config),
            "state_dict": model.state_dict(),
            "stats": {k: np.asarray(v, dtype=np.float32) for k, v in stats.items()}, **extra}


def checkpoint_policy(ckpt: dict) -> str:
    """'dp' or 'bc' (checkpoints of train_bc.py before the key existed are BC's)."""
    return ckpt.get("policy", "dp" if ckpt.get("format") == CHECKPOINT_FORMAT else "bc")


def load_checkpoint(path) -> dict:
    """A DP checkpoint; ValueError in one line for a BC checkpoint or another file."""
    try:
        ckpt = torch.load(str(path), map_location="cpu")
    except Exception as e:  # noqa: BLE001 (torch raises many kinds for a bad file)
        raise ValueError(f"{path}: not a torch checkpoint ({type(e).__name__}: {e})") from None
    if not isinstance(ckpt, dict) or checkpoint_policy(ckpt) != POLICY or \
            ckpt.get("format") != CHECKPOINT_FORMAT:
        policy = checkpoint_policy(ckpt) if isinstance(ckpt, dict) else None
        hint = " (a bc checkpoint: serve it with --policy bc)" if policy == "bc" else ""
        raise ValueError(f"{path}: not an {CHECKPOINT_FORMAT} checkpoint{hint}")
    return ckpt


class DPPredictor:
    """A DP checkpoint loaded for inference. infer(histories) runs one batched sampler call."""

    def __init__(self, path):
        ckpt = load_checkpoint(path)
        self.checkpoint = ckpt
        self.config = ckpt["config"]
        self.stats = {k: np.asarray(v, dtype=np.float32) for k, v in ckpt["stats"].items()}
        self.model = DPNet(self.config)
        self.model.load_state_dict(ckpt["state_dict"])
        self.model.eval()
        self.schedule = Schedule(self.config["train_timesteps"])

    def frame(self, obs: dict) -> torch.Tensor:
        """(frame_dim,) features of one policy observation; KeyError naming a missing key."""
        views, rays, state = bc_model.observation_inputs(obs, self.config, policy=POLICY)
        return frame_features(self.model, views, rays, state, self.stats)[0]

    def predict(self, prev_frames, cur_frames, queries) -> np.ndarray:
        """(N, horizon, 7) from (N, frame_dim) previous and current frame features."""
        cond = conditioning(torch.stack(list(prev_frames)), torch.stack(list(cur_frames)))
        return sample_actions(self.model, self.schedule, cond, queries, self.stats)


# ------------------------------------------------------------------------------------------
# training (train_bc.py --policy dp)


def config_from_args(args, base_config: dict) -> dict:
    """The DP config from train_bc's arguments and its image config (views, cues, ...)."""
    config = {**base_config, **DEFAULT_CONFIG, "policy": POLICY}
    config.pop("chunk", None)
    config.pop("hidden", None)
    for key in ("horizon", "n_action_steps", "down_dims", "train_timesteps", "inference_steps"):
        value = getattr(args, key, None)
        if value is not None:
            config[key] = value
    config["obs_stride"] = args.obs_stride if args.obs_stride is not None else \
        config["n_action_steps"]
    config["sample_seed"] = args.seed
    check_horizon(config)
    return config


def frozen_encoder_source(path):
    """(BC checkpoint dict, its image config) for --encoder frozen:PATH."""
    ckpt = torch.load(str(path), map_location="cpu")
    if not isinstance(ckpt, dict) or checkpoint_policy(ckpt) != "bc" or \
            ckpt.get("format") not in bc_model.READABLE_FORMATS:
        raise ValueError(f"--encoder frozen:{path}: not a BC checkpoint of train_bc.py")
    c = ckpt["config"]
    image_config = {"views": list(c["views"]), "cues": bc_model.config_cues(c),
                    "image_size": c["image_size"], "channels": list(c["channels"]),
                    "encoder": c.get("encoder", "spatial_softmax")}
    if bc_model.rays_channels(image_config):
        image_config["ray_fusion"] = bc_model.ray_fusion(c)
    return ckpt, image_config


def load_frozen_encoders(model: DPNet, bc_ckpt: dict):
    """Copies the BC checkpoint's view encoders into the DP net and freezes them."""
    prefix = "encoders."
    state = {k[len(prefix):]: v for k, v in bc_ckpt["state_dict"].items() if k.startswith(prefix)}
    model.encoders.load_state_dict(state)
    for p in model.encoders.parameters():
        p.requires_grad_(False)


def train(args, config, data, augmented_views, chunk_targets, log=print, snapshot=None):
    """Trains a DP on `data` (train_bc.load_demos) -> (checkpoint dict, facts dict). `args`:
    train_bc's (steps, warmup, batch_size, lr, weight_decay, shift, seed, encoder_source: the
    frozen encoders' BC checkpoint or None); augmented_views and chunk_targets: the trainer's
    augmented image inputs and action windows, shared with BC. After each step k in args.snapshots,
    snapshot(k, checkpoint dict, facts dict) gets the EMA weights of that moment (the learning
    rate still on the schedule of all args.steps)."""
    stats = normalisation(data)
    n = len(data["actions"])
    targets = chunk_targets(data["actions"], data["demo"], data["step"], config["horizon"])
    targets = (targets - stats["action_mid"]) / stats["action_half"]
    targets_t = torch.from_numpy(targets.astype(np.float32))
    state_t = torch.from_numpy(normalise_state(data["state"], stats))
    prev = previous_index(data["demo"], data["step"], config["obs_stride"])

    model = DPNet(config)
    frozen = config["encoder_mode"] == "frozen"
    cache_s = 0.0
    if frozen:
        load_frozen_encoders(model, args.encoder_source)
        t0 = time.monotonic()
        model.eval()
        with torch.no_grad():
            feats = []
            for s in range(0, n, FEATURE_BATCH):
                sl = slice(s, s + FEATURE_BATCH)
                feats.append(model.image_features([
                    bc_model.images_to_tensor(v[sl], None if r is None else r[sl])
                    for v, r in zip(data["views"], data["rays"])]))
            frames = torch.cat([torch.cat(feats), state_t], dim=1)
        cache_s = time.monotonic() - t0
        log(f"train_bc: dp: frozen encoder features of {n} frames cached in {cache_s:.1f} s")
    trainable = [p for p in model.parameters() if p.requires_grad]
    params = sum(p.numel() for p in model.parameters())
    opt = torch.optim.AdamW(trainable, lr=args.lr, weight_decay=args.weight_decay)
    steps = args.steps
    warmup = min(args.warmup, steps // 10)

    def lr_factor(k):
        if k < warmup:
            return (k + 1) / warmup
        return 0.5 * (1 + math.cos(math.pi * (k - warmup) / max(1, steps - warmup)))

    sched = torch.optim.lr_scheduler.LambdaLR(opt, lr_factor)
    schedule = Schedule(config["train_timesteps"])
    ema = EMA(model)
    order_rng = np.random.default_rng(args.seed)
    gen = torch.Generator().manual_seed(args.seed)
    log_every = max(1, steps // 10)

    def batch_frames(idx):
        if frozen:
            return frames[prev[idx]], frames[idx]
        both = np.concatenate([prev[idx], idx])
        views = augmented_views(data, both, args.shift, gen)
        f = torch.cat([model.image_features(views), state_t[both]], dim=1)
        return f[:len(idx)], f[len(idx):]

    def finish(k):
        """The checkpoint and facts of the EMA weights after k steps."""
        train_s = time.monotonic() - start
        net = copy.deepcopy(ema.model).eval()
        probe_idx = np.arange(min(2, n))
        probe_views = [v[probe_idx] for v in data["views"]]
        probe_rays = [None if r is None else r[probe_idx] for r in data["rays"]]
        probe_state = data["state"][probe_idx]
        cur = frame_features(net, probe_views, probe_rays, probe_state, stats)
        probe = {"views": probe_views, "rays": probe_rays, "state": probe_state,
                 "actions": sample_actions(net, schedule, conditioning(cur, cur),
                                           [0] * len(probe_idx), stats)}
        facts = {"steps": k, "scheduled_steps": steps, "warmup": warmup,
                 "final_loss": loss_value, "train_s": train_s,
                 "samples_per_s": seen[0] / train_s, "feature_cache_s": cache_s,
                 "parameters": params, "trainable_parameters": sum(p.numel() for p in trainable),
                 "encoder_mode": config["encoder_mode"], "ema_updates": ema.updates}
        return make_checkpoint(net, stats, {"probe": probe}), facts

    snapshots = set(getattr(args, "snapshots", None) or [])
    seen = [0]  # samples through the network so far
    start = time.monotonic()
    order, pos = order_rng.permutation(n), 0
    total, count, loss_value = 0.0, 0, float("nan")
    model.train()
    if frozen:
        model.encoders.eval()
    for k in range(steps):
        if pos + args.batch_size > n and pos > 0:
            order, pos = order_rng.permutation(n), 0
        idx = np.sort(order[pos:pos + args.batch_size])
        pos += args.batch_size
        f_prev, f_cur = batch_frames(idx)
        cond = conditioning(f_prev, f_cur)
        x0 = targets_t[idx]
        noise = torch.randn(x0.shape, generator=gen)
        t = torch.randint(0, schedule.timesteps, (len(idx),), generator=gen)
        loss = F.mse_loss(model(schedule.q_sample(x0, t, noise), t, cond), noise)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        ema.update(model)
        total += loss.item() * len(idx)
        count += len(idx)
        seen[0] += len(idx)
        if (k + 1) % log_every == 0 or k + 1 == steps:
            loss_value = total / count  # the mean since the last line
            rate = seen[0] / (time.monotonic() - start)
            log(f"train_bc: dp: step {k + 1}/{steps} loss {loss_value:.4f} "
                f"lr {sched.get_last_lr()[0]:.2e} {rate:.0f} samples/s")
            total, count = 0.0, 0
        if k + 1 in snapshots and snapshot is not None:
            snapshot(k + 1, *finish(k + 1))
    return finish(steps)

