"""The reference server's command line (scripts/serve_policy.py, python3 -m axisbench.serve):
its options, then axisbench.serve.server.serve."""

import argparse
import asyncio
import logging
import sys

from axisbench.serve import faults, server
from axisbench.serve.policies import POLICIES


def parse_args(argv=None):
    p = argparse.ArgumentParser(
        description="Serve a reference policy over openpi's websocket protocol.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=faults.HELP)
    p.add_argument("--policy", choices=sorted(POLICIES), required=True)
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8000, help="0: the system picks a free port")
    p.add_argument("--seed", type=int, default=0, help="noise: random seed")
    p.add_argument("--scale", type=float, default=0.01, help="noise: stddev of displacements")
    p.add_argument("--target", default="bowl", help="oracle: the object to reach")
    p.add_argument("--grasp-dz", type=float, default=0.005,
                   help="oracle: grasp height above the object's centre, m")
    p.add_argument("--lift", type=float, default=0.15, help="oracle: lift after closing, m")
    p.add_argument("--checkpoint", default=None,
                   help="bc, dp: checkpoint from train_bc.py (dp: train_bc.py --policy dp)")
    p.add_argument("--route", action="append", default=[], metavar="TASK=CHECKPOINT",
                   help="bc, dp: one checkpoint per task, chosen by the observation's prompt "
                        "(the task's instruction); repeat for each task of a suite")
    p.add_argument("--threads", type=int, default=1, help="bc, dp: torch threads")
    p.add_argument("--batch-invariant", action="store_true",
                   help="bc, dp: answer a batch with one forward pass per entry, so every answer "
                        "is bit for bit the unbatched one (one pass for the batch is faster, and "
                        "may differ in the last float32 bits)")
    p.add_argument("--temporal-ensemble", type=float, default=None, metavar="M",
                   help="bc: reply with one action a step, the weighted mean of every chunk "
                        "predicted for it (ACT's temporal ensembling, weights exp(-M i), i = 0 "
                        "the oldest; ACT's M = 0.01); needs a chunked checkpoint")
    p.add_argument("--action-dim", type=int, default=7)
    p.add_argument("--chunk", type=int, default=None,
                   help="reply with H actions, shape (H, action_dim); default one, (action_dim,)")
    p.add_argument("--max-size-mb", type=int, default=64, help="largest request accepted")
    p.add_argument("--max-batch", type=int, default=None, metavar="N",
                   help="accept {\"batch\": [...]} requests of up to N observations (advertised "
                        "as max_batch); bc runs one forward pass per batch")
    p.add_argument("--latency-ms", type=float, default=0.0, metavar="L",
                   help="simulated server: every request takes at least L ms, whatever its batch "
                        "size (advertised as simulated_latency_ms)")
    p.add_argument("--observation-keys", default=None, metavar="KEY[,KEY...]",
                   help="advertise these as the keys the policy reads (metadata "
                        "\"observation_keys\"), so the harness sends only them; default: the "
                        "policy's own (bc, dp: their checkpoints'; zero, noise, oracle say "
                        "nothing and get every key)")
    p.add_argument("--no-fast-unmask", action="store_true",
                   help="keep websockets' pure-Python frame unmasking (see use_fast_unmask)")
    p.add_argument("--startup-delay", type=float, default=0.0,
                   help="testing aid: seconds to wait before listening")
    p.add_argument("--fault", choices=faults.FAULTS, default=None, help="testing aid (see below)")
    p.add_argument("--fault-after", type=int, default=0, metavar="N",
                   help="testing aid: the first N requests are answered normally")
    p.add_argument("--fault-count", type=int, default=0, metavar="M",
                   help="testing aid: the fault hits M requests (0: all from then on)")
    p.add_argument("--fault-every", type=int, default=1, metavar="K",
                   help="testing aid: the fault hits every K-th request from --fault-after on "
                        "(2: one request in two)")
    p.add_argument("--fault-log", default=None, metavar="FILE",
                   help="testing aid: append a JSON line per request the fault hit, naming the "
                        "episodes it hit (see below)")
    p.add_argument("--fault-delay", type=float, default=1.0, help="testing aid: delay, seconds")
    p.add_argument("--fault-entry", type=int, default=0, metavar="I",
                   help="testing aid: the batch entry entry-nan and entry-missing hit")
    p.add_argument("-v", "--verbose", action="store_true", help="log each connection")
    p.add_argument("--stats", default=None, metavar="FILE",
                   help="on stop, write what the policy measured as JSON (bc: queries, inference "
                        "median and p90 in ms, the CPU kernels' provenance)")
    p.add_argument("--record-keys", default=None, metavar="FILE",
                   help="write the first observation's keys with dtype and shape as JSON")
    args = p.parse_args(argv)
    if args.chunk is not None and args.chunk < 1:
        p.error("--chunk must be at least 1")
    if args.action_dim < 1:
        p.error("--action-dim must be at least 1")
    if args.max_batch is not None and args.max_batch < 1:
        p.error("--max-batch must be at least 1")
    if args.fault_every < 1:
        p.error("--fault-every must be at least 1")
    if args.latency_ms < 0:
        p.error("--latency-ms must not be negative")
    if args.temporal_ensemble is not None and (args.policy != "bc" or
                                               not args.temporal_ensemble >= 0):
        p.error("--temporal-ensemble M: for --policy bc, M >= 0")
    if args.observation_keys is not None:
        args.observation_keys = [k for k in args.observation_keys.split(",") if k]
        if not args.observation_keys:
            p.error("--observation-keys: name at least one key")
    if args.route and (args.policy not in ("bc", "dp") or args.checkpoint is not None):
        p.error("--route serves bc or dp checkpoints, one per task, instead of --checkpoint")
    return args


def main(argv=None):
    args = parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        stream=sys.stderr, format="serve_policy: %(levelname)s: %(message)s")
    asyncio.run(server.serve(args))

