"""Where a BC training step's time goes, and how far it is from this CPU's limit.

    scripts/bench_train.py [--views front,wrist] [--cues none|image|rays] [--image-size 64]
        [--batch-size 64] [--chunk 8] [--steps 40] [--threads 2] [--augmentation fused|loop]
        [--profile N] [--json OUT]

Trains the BC network of train_bc.py on synthetic data of the given shapes (the cost of a step
does not depend on the pixel values) and times each part of every step: the batch (indexing
the in-memory uint8 dataset, the random shift, the conversion to float tensors), the forward
pass, the loss and backward pass, and the optimiser step. Then it states the network's
floating-point operations per training sample (counted from its layers' shapes: a forward
pass's multiply-adds times two, a backward pass twice the forward, less the first convolution's
gradient with respect to the input, which is never needed) and this CPU's measured throughput
on a matrix product and on the network's own largest convolution, so that the gap between the
samples/s it trains at and the machine's limit is a number.

--augmentation loop times the trainer's first augmentation (train_bc.random_shift: the float
images padded and cropped one sample at a time), fused the one it trains with now
(train_bc.augmented_views: the crop cut from the edge-padded uint8 images, then converted); the
two give the same tensors bit for bit (tests/python/test_bc.py), so the same weights.

Run it on an otherwise idle machine: it is a benchmark.
"""

import argparse
import json
import time

import numpy as np

from axisbench import bc_model, numerics, train_bc

torch = numerics.import_torch()
import torch.nn as nn  # noqa: E402
import torch.nn.functional as F  # noqa: E402

CUE_CHOICES = {
    "none": [],
    "image": [{"name": "axis_cue", "kind": "image"}],
    "rays": [{"name": "plucker_64", "kind": "rays"}],
}


def synthetic_data(config, samples, seed=0):
    """train_bc.load_demos's arrays for `samples` random frames of 40-step demonstrations."""
    rng = np.random.default_rng(seed)
    size = config["image_size"]
    channels = bc_model.view_channels(config)
    rays = bc_model.rays_channels(config)
    views = [rng.integers(0, 256, (samples, size, size, channels), dtype=np.uint8)
             for _ in config["views"]]
    ray_arrays = [rng.standard_normal((samples, size, size, rays)).astype(np.float32) if rays
                  else None for _ in config["views"]]
    return {"views": views, "rays": ray_arrays,
            "state": rng.standard_normal((samples, bc_model.STATE_DIM)).astype(np.float32),
            "actions": rng.standard_normal((samples, bc_model.ACTION_DIM)).astype(np.float32),
            "demo": np.arange(samples) // 40, "step": np.arange(samples) % 40}


def forward_flops(model, views, state):
    """Floating-point operations of one forward pass per sample, from the convolutions' and
    linear layers' shapes (2 per multiply-add; norms, activations and the softmax left out),
    and those of each view's first convolution (whose input gradient a backward pass skips)."""
    counts = {"total": 0, "first_conv": 0}
    firsts = {id(enc.conv[0]) for enc in model.encoders}
    hooks = []

    def conv_hook(module, inputs, output):
        k = module.kernel_size[0] * module.kernel_size[1]
        flops = 2 * module.in_channels // module.groups * k * output[0].numel()
        counts["total"] += flops
        if id(module) in firsts:
            counts["first_conv"] += flops

    def linear_hook(module, inputs, output):
        counts["total"] += 2 * module.in_features * module.out_features

    for m in model.modules():
        if isinstance(m, nn.Conv2d):
            hooks.append(m.register_forward_hook(conv_hook))
        elif isinstance(m, nn.Linear):
            hooks.append(m.register_forward_hook(linear_hook))
    with torch.no_grad():
        model([v[:1] for v in views], state[:1])
    for h in hooks:
        h.remove()
    return counts


def timed(fn, repeats):
    """Seconds per call of fn, the best of three runs of `repeats` calls after one warm-up."""
    fn()
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeats)
    return best


def machine_throughput(model, views):
    """GFLOP/s of a 512^3 float32 matrix product and of the network's largest convolution
    (forward, at the benchmark's batch), at torch's thread count."""
    a, b = torch.randn(512, 512), torch.randn(512, 512)
    matmul = 2 * 512 ** 3 / timed(lambda: a @ b, 20) / 1e9
    # The largest convolution: the one with the most operations per sample.
    shapes = {}
    hooks = [m.register_forward_hook(lambda m, i, o: shapes.__setitem__(m, (i[0].shape, o.shape)))
             for m in model.modules() if isinstance(m, nn.Conv2d)]
    with torch.no_grad():
        model(views, torch.zeros(views[0].shape[0], bc_model.STATE_DIM))
    for h in hooks:
        h.remove()

    def ops(m):
        k = m.kernel_size[0] * m.kernel_size[1]
        return 2 * m.in_channels * k * shapes[m][1][1:].numel()

    conv = max(shapes, key=ops)
    x = torch.randn(shapes[conv][0])
    with torch.no_grad():
        seconds = timed(lambda: conv(x), 20)
    return {"matmul_gflops": matmul,
            "conv_gflops": ops(conv) * x.shape[0] / seconds / 1e9,
            "conv": f"{conv.in_channels}->{conv.out_channels} {conv.kernel_size[0]}x"
                    f"{conv.kernel_size[1]} stride {conv.stride[0]} on {tuple(x.shape)}"}


def loop_views(data, idx, pad, generator):
    """The first augmentation: float tensors first, then train_bc.random_shift."""
    return [train_bc.random_shift(bc_model.images_to_tensor(v[idx], None if r is None else r[idx]),
                                  pad, generator)
            for v, r in zip(data["views"], data["rays"])]


def profile_operators(model, opt, views_of, data, state, targets, args, rng, gen):
    """The --profile most expensive torch operators over 10 more training steps, by their own
    CPU time (children excluded): [{name, self_ms_per_step, share}]."""
    steps = 10
    with torch.autograd.profiler.profile() as prof:
        for _ in range(steps):
            idx = np.sort(rng.choice(args.samples, args.batch_size, replace=False))
            loss = F.mse_loss(model(views_of(data, idx, args.shift, gen), state[idx]), targets[idx])
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
    events = prof.key_averages()
    total = sum(e.self_cpu_time_total for e in events)
    top = sorted(events, key=lambda e: e.self_cpu_time_total, reverse=True)[:args.profile]
    return [{"name": e.key, "self_ms_per_step": e.self_cpu_time_total / 1e3 / steps,
             "share": e.self_cpu_time_total / total} for e in top]


def run(args):
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    config = {"views": args.views, "cues": CUE_CHOICES[args.cues],
              "image_size": args.image_size, "chunk": args.chunk,
              "channels": [16, 32, 32, 32], "hidden": 256, "encoder": "spatial_softmax"}
    if bc_model.rays_channels(config):
        config["ray_fusion"] = "embed"
    data = synthetic_data(config, args.samples)
    model = bc_model.BCNet(config)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3, weight_decay=1e-4)
    targets = torch.from_numpy(train_bc.chunk_targets(data["actions"], data["demo"],
                                                      data["step"], args.chunk))
    state = torch.from_numpy(data["state"])
    views_of = train_bc.augmented_views if args.augmentation == "fused" else loop_views
    gen = torch.Generator().manual_seed(0)
    rng = np.random.default_rng(0)
    parts = {"batch": 0.0, "forward": 0.0, "backward": 0.0, "optimizer": 0.0}
    model.train()
    for step in range(args.warmup + args.steps):
        t0 = time.perf_counter()
        idx = np.sort(rng.choice(args.samples, args.batch_size, replace=False))
        views = views_of(data, idx, args.shift, gen)
        t1 = time.perf_counter()
        pred = model(views, state[idx])
        t2 = time.perf_counter()
        loss = F.mse_loss(pred, targets[idx])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        t3 = time.perf_counter()
        opt.step()
        t4 = time.perf_counter()
        if step >= args.warmup:
            for k, dt in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
                parts[k] += dt
    step_s = sum(parts.values()) / args.steps
    operators = profile_operators(model, opt, views_of, data, state, targets, args, rng, gen) \
        if args.profile else []
    flops = forward_flops(model, views, state[idx])
    train_flops = 3 * flops["total"] - flops["first_conv"]
    model.eval()
    machine = machine_throughput(model, views)
    samples_per_s = args.batch_size / step_s
    return {
        "config": {"views": config["views"], "cues": args.cues, "image_size": args.image_size,
                   "batch_size": args.batch_size, "chunk": args.chunk, "threads": args.threads,
                   "augmentation": args.augmentation, "shift": args.shift},
        "step_ms": {k: 1e3 * v / args.steps for k, v in parts.items()} | {"total": 1e3 * step_s},
        "samples_per_s": samples_per_s,
        "forward_mflops_per_sample": flops["total"] / 1e6,
        "train_mflops_per_sample": train_flops / 1e6,
        "achieved_gflops": samples_per_s * train_flops / 1e9,
        "machine": machine,
        "operators": operators,
        "numerics": numerics.provenance(),
    }


def print_result(r):
    c = r["config"]
    print(f"bench_train: {','.join(c['views'])} views, cues {c['cues']}, {c['image_size']} px, "
          f"batch {c['batch_size']}, chunk {c['chunk']}, {c['threads']} threads, "
          f"augmentation {c['augmentation']}")
    ms = r["step_ms"]
    print("| part | ms per step | share |")
    print("| --- | --- | --- |")
    for k in ("batch", "forward", "backward", "optimizer", "total"):
        print(f"| {k} | {ms[k]:.2f} | {100 * ms[k] / ms['total']:.0f} % |")
    if r["operators"]:
        print("| operator (own time) | ms per step | share |")
        print("| --- | --- | --- |")
        for o in r["operators"]:
            print(f"| {o['name']} | {o['self_ms_per_step']:.2f} | {100 * o['share']:.0f} % |")
    m = r["machine"]
    print(f"samples/s {r['samples_per_s']:.0f}; {r['train_mflops_per_sample']:.1f} MFLOP per "
          f"training sample ({r['forward_mflops_per_sample']:.1f} forward) -> "
          f"{r['achieved_gflops']:.1f} GFLOP/s achieved; this CPU: matmul 512^3 "
          f"{m['matmul_gflops']:.1f} GFLOP/s, largest convolution ({m['conv']}) "
          f"{m['conv_gflops']:.1f} GFLOP/s")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--views", default="front,wrist")
    p.add_argument("--cues", choices=sorted(CUE_CHOICES), default="none")
    p.add_argument("--image-size", type=int, default=64)
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--chunk", type=int, default=8)
    p.add_argument("--shift", type=int, default=4)
    p.add_argument("--samples", type=int, default=3200, help="synthetic dataset size")
    p.add_argument("--steps", type=int, default=40, help="timed steps")
    p.add_argument("--warmup", type=int, default=5, help="untimed steps first")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--augmentation", choices=("fused", "loop"), default="fused")
    p.add_argument("--profile", type=int, default=0, metavar="N",
                   help="also list the N torch operators that take the most time (10 more steps "
                        "under torch's profiler)")
    p.add_argument("--json", help="also write the figures here")
    args = p.parse_args(argv)
    args.views = [v for v in args.views.split(",") if v]
    if not args.views or any(v not in bc_model.VIEWS for v in args.views):
        p.error(f"--views: a comma-separated subset of {', '.join(bc_model.VIEWS)}")
    if min(args.steps, args.batch_size, args.image_size) < 1 or args.samples < args.batch_size:
        p.error("--steps, --batch-size and --image-size must be positive, --samples at least "
                "--batch-size")
    result = run(args)
    print_result(result)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
            f.write("\n")
    return 0
