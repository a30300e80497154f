"""Reference policy server for axisbench, speaking openpi's websocket policy protocol.

Protocol (DESIGN.md, "Wire protocol"): after the websocket handshake the server sends one
msgpack map of metadata; then, for each binary frame holding a msgpack map (the observation),
it replies with one binary frame holding a msgpack map {"actions": float32 array of shape
(H, action_dim) or (action_dim,), "server_timing": {...}, ...}. numpy arrays travel as maps
with bin keys b"__ndarray__" -> True, b"data", b"dtype", b"shape". When handling a request
raises, the server sends the traceback as a text frame and closes the connection (code 1011).

Batched requests (--max-batch N, advertised as "max_batch" in the metadata): a frame
{"batch": [obs, ...]} of at most N observations is answered by {"batch": [reply, ...]}, one
reply per observation in order, each what an unbatched request would get, with one
"server_timing" and "request_index" for the frame. --latency-ms L makes every request, batched
or not, take at least L ms (a simulated GPU model: the time does not grow with the batch; the
wait does not block other connections).

Policies are classes with infer(obs) -> dict, infer_batch(list) -> list of dicts (default:
infer per entry) and reset(); add one to POLICIES to serve it.

Run with Debian's interpreter (/usr/bin/python3: numpy, msgpack, websockets 10.4). On start
the server prints one line to stdout, "serve_policy: listening on ws://HOST:PORT" (with the
port the system chose for --port 0); logs go to stderr.
"""

import argparse
import asyncio
import importlib
import json
import logging
import pathlib
import signal
import sys
import time
import traceback

import numpy as np
import websockets
import websockets.exceptions

from axisbench import paths
from axisbench.protocol import packb, unpackb

logger = logging.getLogger("serve_policy")

# ------------------------------------------------------------------------------------------
# policies


class BasePolicy:
    """A policy: infer(obs) -> dict holding "actions"; reset() forgets episode state."""

    name = "base"

    def __init__(self, args):
        self.action_dim = args.action_dim
        self.chunk = args.chunk  # None: one action of shape (action_dim,)

    def action_shape(self):
        return (self.action_dim,) if self.chunk is None else (self.chunk, self.action_dim)

    def metadata(self) -> dict:
        return {
            "policy": self.name,
            "action_dim": self.action_dim,
            "action_horizon": 1 if self.chunk is None else self.chunk,
            "server": "axisbench scripts/serve_policy.py",
        }

    def infer(self, obs: dict) -> dict:
        raise NotImplementedError

    def infer_batch(self, observations: list) -> list:
        """One reply per observation, in order."""
        return [self.infer(obs) for obs in observations]

    def load_predictor(self, args, module_name, predictor):
        """(module, module.<predictor>(args.checkpoint)) for a learned policy: the module (one
        of this package's) pins the CPU kernels and imports torch; a missing or wrong-kind
        checkpoint exits with one line."""
        if args.checkpoint is None:
            raise SystemExit(f"serve_policy: --policy {self.name} needs --checkpoint")
        module = importlib.import_module(f"axisbench.{module_name}")
        module.torch.set_num_threads(args.threads)
        try:
            loaded = getattr(module, predictor)(args.checkpoint)
        except ValueError as e:
            raise SystemExit(f"serve_policy: --policy {self.name}: {e}") from None
        self.checkpoint_file = str(pathlib.Path(args.checkpoint).resolve())
        self.demos_file = str(loaded.checkpoint.get("train", {}).get("demos_file", ""))
        return module, loaded

    def checkpoint_metadata(self) -> dict:
        """A learned policy's files: the checkpoint served and the demonstrations it learned."""
        return {"checkpoint": self.checkpoint_file, "demos_file": self.demos_file}

    def reset(self) -> None:
        pass

    def close(self) -> None:
        """Called once when the server stops."""

    def stats(self) -> dict:
        """What the server reports of its run when it stops (serve_policy --stats)."""
        return {"policy": self.name}


class ZeroPolicy(BasePolicy):
    """Always the zero action: no motion, gripper at 0."""

    name = "zero"

    def infer(self, obs):
        return {"actions": np.zeros(self.action_shape(), dtype=np.float32)}


class NoisePolicy(BasePolicy):
    """Gaussian displacements (stddev --scale, metres and radians), gripper uniform in
    [-1, 1]; the sequence depends on --seed only."""

    name = "noise"

    def __init__(self, args):
        super().__init__(args)
        self.seed = args.seed
        self.scale = args.scale
        self.rng = np.random.default_rng(self.seed)

    def infer(self, obs):
        a = self.rng.normal(0.0, self.scale, self.action_shape())
        a[..., -1] = self.rng.uniform(-1.0, 1.0, a[..., -1].shape)
        return {"actions": a.astype(np.float32)}

    def reset(self):
        self.rng = np.random.default_rng(self.seed)


class OraclePolicy(BasePolicy):
    """Reaches the object named --target from the privileged keys that `axisbench eval
    --privileged` adds ("privileged/<target>_pos"), with the TCP position from
    "observation/state": above it, down to its centre + --grasp-dz, close, lift by --lift.
    Stateless (each reply follows from the observation), so it needs no reset."""

    name = "oracle"
    approach = 0.10      # m above the grasp point before descending
    max_step = 0.02      # m per action
    xy_tolerance = 0.004
    z_tolerance = 0.004
    closed_below = 0.098  # m finger opening: the gripper has closed on something

    def __init__(self, args):
        super().__init__(args)
        self.target = args.target
        self.grasp_dz = args.grasp_dz
        self.lift = args.lift

    def infer(self, obs):
        key = f"privileged/{self.target}_pos"
        if key not in obs:
            raise KeyError(f"oracle needs {key}: run axisbench eval with --privileged")
        state = np.asarray(obs["observation/state"], dtype=np.float64)
        tcp, opening = state[:3], state[6] + state[7]
        grasp = np.asarray(obs[key], dtype=np.float64) + [0.0, 0.0, self.grasp_dz]
        above = grasp + [0.0, 0.0, self.approach]
        gripper = -1.0
        xy_error = np.linalg.norm(tcp[:2] - grasp[:2])
        if opening < self.closed_below and tcp[2] < grasp[2] + self.approach:
            goal, gripper = grasp + [0.0, 0.0, self.lift], 1.0  # holding: lift
        elif xy_error > self.xy_tolerance:
            # Travel at the approach height; rise first if below it.
            goal = above if tcp[2] >= above[2] - 0.02 else np.array([tcp[0], tcp[1], above[2]])
        elif abs(tcp[2] - grasp[2]) > self.z_tolerance:
            goal = grasp
        else:
            goal, gripper = grasp, 1.0
        delta = goal - tcp
        norm = np.linalg.norm(delta)
        if norm > self.max_step:
            delta *= self.max_step / norm
        action = np.zeros(self.action_dim, dtype=np.float32)
        action[:3] = delta
        action[-1] = gripper
        shape = self.action_shape()
        return {"actions": np.broadcast_to(action, shape).astype(np.float32)}


class BCPolicy(BasePolicy):
    """The behaviour-cloning policy in --checkpoint (axisbench.train_bc; the network and its
    preprocessing are axisbench.bc_model's, shared with training). Replies with its action
    chunk: (7,) for a checkpoint trained with --chunk 1, else (H, 7). Stateless. torch is
    imported here only, so the other policies run without it; --threads torch threads."""

    name = "bc"

    def __init__(self, args):
        super().__init__(args)
        self.bc_model, self.predictor = self.load_predictor(args, "bc_model", "Predictor")
        self.batch_invariant = args.batch_invariant
        self.chunk = self.predictor.config["chunk"]
        self.action_dim = self.bc_model.ACTION_DIM
        self.infer_ms = []

    def metadata(self):
        meta = super().metadata()
        meta.update(self.checkpoint_metadata())
        meta["bc_config"] = self.predictor.config
        meta["batch_invariant"] = self.batch_invariant
        meta["cues"] = [c["name"] for c in self.bc_model.config_cues(self.predictor.config)]
        return meta

    def infer(self, obs):
        start = time.monotonic()
        actions = self.predictor.infer(obs)
        self.infer_ms.append((time.monotonic() - start) * 1e3)
        return {"actions": actions[0] if self.chunk == 1 else actions}

    def infer_batch(self, observations):
        """One forward pass for the whole batch, or one per entry with --batch-invariant."""
        start = time.monotonic()
        actions = self.predictor.infer_batch(observations, one_pass=not self.batch_invariant)
        self.infer_ms.append((time.monotonic() - start) * 1e3)
        return [{"actions": a[0] if self.chunk == 1 else a} for a in actions]

    def stats(self):
        out = {**super().stats(), "queries": len(self.infer_ms),
               "numerics": self.bc_model.numerics.provenance()}
        if self.infer_ms:
            ms = np.asarray(self.infer_ms)
            out.update(infer_ms_p50=float(np.median(ms)), infer_ms_p90=float(np.percentile(ms, 90)))
        return out

    def close(self):
        s = self.stats()
        if s["queries"]:
            print(f"serve_policy: bc: {s['queries']} queries, inference (preprocessing + forward) "
                  f"median {s['infer_ms_p50']:.2f} ms, p90 {s['infer_ms_p90']:.2f} ms",
                  file=sys.stderr, flush=True)


class DPPolicy(BasePolicy):
    """The Diffusion Policy in --checkpoint (train_bc.py --policy dp; network, sampler and
    preprocessing are axisbench.dp_model's). Replies with the n_action_steps (8) executed actions
    of each prediction, shape (8, 7), so the harness asks again every 8 steps (sweep
    replan_steps 0 or 8; the checkpoint pairs frames that far apart).

    Observation horizon 2: the server keeps each stream's previous observation features (a
    stream is one episode: per connection, per position in a batched request, or per value of
    an optional integer key "observation/episode" where the client sends one). A stream's first
    query repeats its observation. The harness sends no reset over the wire, so a new episode is
    seen by: the optional integer key "observation/step" being 0 (or not after the previous
    one); else the TCP standing at the training demonstrations' start pose (within
    DP_START_TOLERANCE_M of it: every episode starts there, and a robot that has not left it
    since sees the same state and scene anyway) or jumping more than DP_MAX_TRAVEL_M from the
    previous query's."""

    name = "dp"
    STEP_KEY = "observation/step"
    EPISODE_KEY = "observation/episode"
    DP_START_TOLERANCE_M = 0.002
    DP_MAX_TRAVEL_M = 0.5
    MAX_STREAMS = 4096  # streams keyed by "observation/episode" kept, the oldest dropped

    def __init__(self, args):
        super().__init__(args)
        self.batch_invariant = args.batch_invariant
        import weakref
        self.dp_model, self.predictor = self.load_predictor(args, "dp_model", "DPPredictor")
        config = self.predictor.config
        self.chunk = config["n_action_steps"]
        self.action_dim = self.dp_model.ACTION_DIM
        stats = self.predictor.stats
        self.start_tcp = stats.get("start_tcp")
        self.start_tolerance = self.DP_START_TOLERANCE_M + float(stats.get("start_spread", 0.0))
        self.by_connection = weakref.WeakKeyDictionary()  # asyncio task -> {position: stream}
        self.by_episode = {}
        self.local = {}
        self.infer_ms, self.new_episodes = [], 0

    def metadata(self):
        meta = super().metadata()
        meta.update(self.checkpoint_metadata())
        meta["dp_config"] = self.predictor.config
        meta["cues"] = [c["name"] for c in
                        self.dp_model.bc_model.config_cues(self.predictor.config)]
        meta["optional_keys"] = [self.STEP_KEY, self.EPISODE_KEY]
        return meta

    def reset(self):
        self.by_connection.clear()
        self.by_episode.clear()
        self.local.clear()

    def _stream(self, obs, position):
        """The history of the stream `obs` belongs to (a dict, empty when new)."""
        if self.EPISODE_KEY in obs:
            key = int(np.asarray(obs[self.EPISODE_KEY]).reshape(-1)[0])
            if key not in self.by_episode and len(self.by_episode) >= self.MAX_STREAMS:
                self.by_episode.pop(next(iter(self.by_episode)))
            return self.by_episode.setdefault(key, {})
        import asyncio
        try:
            task = asyncio.current_task()  # the connection's handler
        except RuntimeError:  # called outside an event loop (tools, tests)
            task = None
        streams = self.local if task is None else self.by_connection.setdefault(task, {})
        return streams.setdefault(position, {})

    def _new_episode(self, obs, stream, tcp):
        if "frame" not in stream:
            return True
        if self.STEP_KEY in obs:
            step = int(np.asarray(obs[self.STEP_KEY]).reshape(-1)[0])
            return step == 0 or step <= stream.get("step", -1)
        if self.start_tcp is not None and \
                np.linalg.norm(tcp - self.start_tcp) <= self.start_tolerance:
            return True
        return bool(np.linalg.norm(tcp - stream["tcp"]) > self.DP_MAX_TRAVEL_M)

    def infer_batch(self, obs_list):
        """One batched sampler call for a list of observations (each its own stream), or one
        call per entry with --batch-invariant (each answer then the unbatched one, bit for bit)."""
        if self.batch_invariant and len(obs_list) > 1:
            return [self._infer(obs_list[i:i + 1], i)[0] for i in range(len(obs_list))]
        return self._infer(obs_list)

    def _infer(self, obs_list, first_position=0):
        start = time.monotonic()
        prev, cur, queries, streams = [], [], [], []
        for position, obs in enumerate(obs_list, start=first_position):
            frame = self.predictor.frame(obs)
            tcp = np.asarray(obs[self.dp_model.bc_model.STATE_KEY], np.float64).reshape(-1)[:3]
            stream = self._stream(obs, position)
            if self._new_episode(obs, stream, tcp):
                stream.clear()
                stream.update(frame=frame, queries=0)
                self.new_episodes += 1
            prev.append(stream["frame"])
            cur.append(frame)
            queries.append(stream["queries"])
            stream.update(frame=frame, tcp=tcp, queries=stream["queries"] + 1)
            if self.STEP_KEY in obs:
                stream["step"] = int(np.asarray(obs[self.STEP_KEY]).reshape(-1)[0])
            streams.append(stream)
        actions = self.predictor.predict(prev, cur, queries)[:, :self.chunk]
        elapsed = (time.monotonic() - start) * 1e3
        self.infer_ms.extend([elapsed / len(obs_list)] * len(obs_list))
        return [{"actions": a} for a in actions]

    def infer(self, obs):
        return self.infer_batch([obs])[0]

    def stats(self):
        out = {**super().stats(), "queries": len(self.infer_ms),
               "episodes_seen": self.new_episodes,
               "numerics": self.dp_model.numerics.provenance()}
        if self.infer_ms:
            ms = np.asarray(self.infer_ms)
            out.update(infer_ms_p50=float(np.median(ms)), infer_ms_p90=float(np.percentile(ms, 90)))
        return out

    def close(self):
        s = self.stats()
        if s["queries"]:
            print(f"serve_policy: dp: {s['queries']} queries, {s['episodes_seen']} episodes, "
                  f"inference (preprocessing + sampler) median {s['infer_ms_p50']:.2f} ms, "
                  f"p90 {s['infer_ms_p90']:.2f} ms", file=sys.stderr, flush=True)


POLICIES = {cls.name: cls for cls in (ZeroPolicy, NoisePolicy, OraclePolicy, BCPolicy, DPPolicy)}


class RoutedPolicy(BasePolicy):
    """One learned policy per task behind one server, for a suite whose tasks share it
    (`axisbench suite run`): --route TASK=CHECKPOINT, once per task, serves --policy's kind with
    each checkpoint, and each observation goes to the one whose task's instruction
    (tasks/TASK.json) is its "prompt". A prompt that no route names fails the request, naming
    it and the routes. A batch is split by prompt and answered in its order."""

    def __init__(self, args):
        super().__init__(args)
        kind = POLICIES[args.policy]
        self.name = f"{kind.name} routed by prompt"
        self.routes = {}  # instruction -> (task, policy)
        for item in args.route:
            task, sep, checkpoint = item.partition("=")
            task_file = paths.ROOT / "tasks" / f"{task}.json"
            if not sep or not checkpoint:
                raise SystemExit(f"serve_policy: --route {item!r}: expected TASK=CHECKPOINT")
            if not task_file.is_file():
                raise SystemExit(f"serve_policy: --route {item!r}: no task file {task_file}")
            instruction = json.loads(task_file.read_text())["instruction"]
            if instruction in self.routes:
                raise SystemExit(f"serve_policy: --route {item!r}: the prompt {instruction!r} "
                                 f"is routed already (to {self.routes[instruction][0]})")
            self.routes[instruction] = (task, kind(argparse.Namespace(
                **{**vars(args), "checkpoint": checkpoint})))
        first = next(iter(self.routes.values()))[1]
        self.action_dim, self.chunk = first.action_dim, first.chunk

    def metadata(self):
        meta = super().metadata()
        meta["routes"] = {task: p.metadata() for task, p in self.routes.values()}
        return meta

    def policy_of(self, obs):
        prompt = obs.get("prompt")
        if prompt not in self.routes:
            known = ", ".join(f"{p!r} ({t})" for p, (t, _) in self.routes.items())
            raise ValueError(f"no --route for the prompt {prompt!r} (routed: {known})")
        return self.routes[prompt][1]

    def infer(self, obs):
        return self.policy_of(obs).infer(obs)

    def infer_batch(self, observations):
        groups = {}
        for i, obs in enumerate(observations):
            groups.setdefault(id(self.policy_of(obs)), (self.policy_of(obs), []))[1].append(i)
        replies = [None] * len(observations)
        for policy, indices in groups.values():
            for i, reply in zip(indices, policy.infer_batch([observations[i] for i in indices])):
                replies[i] = reply
        return replies

    def reset(self):
        for _, p in self.routes.values():
            p.reset()

    def close(self):
        for _, p in self.routes.values():
            p.close()

    def stats(self):
        return {**super().stats(), "routes": {t: p.stats() for t, p in self.routes.values()}}

# ------------------------------------------------------------------------------------------
# faults (testing aids)

FAULTS = ("nan", "bad-shape", "text-error", "hang", "delay", "close",
          "batch-short", "entry-nan", "entry-missing")


class InjectedFault(RuntimeError):
    pass


class Faults:
    """Which requests (numbered from 0 across all connections) get the fault."""

    def __init__(self, args):
        self.kind = args.fault
        self.after = args.fault_after
        self.count = args.fault_count
        self.delay = args.fault_delay
        self.entry = args.fault_entry

    def applies(self, index: int) -> bool:
        if self.kind is None or index < self.after:
            return False
        return self.count == 0 or index < self.after + self.count


# ------------------------------------------------------------------------------------------
# server


def _numpy_apply_mask(data, mask: bytes) -> bytes:
    """websockets' apply_mask (XOR with the 4-byte client mask, repeated) through numpy."""
    n = len(data)
    out = np.frombuffer(data, dtype=np.uint8).copy()
    head = n - n % 4
    out[:head].view(np.uint32).__ixor__(np.frombuffer(mask, dtype=np.uint32)[0])
    out[head:] ^= np.frombuffer(mask, dtype=np.uint8)[: n - head]
    return out.tobytes()


def use_fast_unmask() -> bool:
    """Without websockets' C speedups (Debian's package has none), unmasking a client's frame
    runs in pure Python: 2.5 ms for four 256x256 images, most of a query's round trip. numpy
    does it in a fraction of that. Replaces the function in the modules that framing uses;
    returns whether it did."""
    try:
        import websockets.speedups  # noqa: F401
        return False
    except ImportError:
        pass
    patched = False
    for module_name in ("websockets.frames", "websockets.legacy.framing"):
        try:
            module = importlib.import_module(module_name)
        except ImportError:
            continue
        if hasattr(module, "apply_mask"):
            module.apply_mask = _numpy_apply_mask
            patched = True
    return patched



def describe_observation(obs: dict) -> dict:
    """{key: {"dtype", "shape"}} of an observation's arrays, {key: {"type"}} for the rest."""
    out = {}
    for key, value in sorted(obs.items(), key=lambda kv: str(kv[0])):
        key = key.decode() if isinstance(key, bytes) else str(key)
        if isinstance(value, np.ndarray):
            out[key] = {"dtype": value.dtype.str, "shape": list(value.shape)}
        else:
            out[key] = {"type": type(value).__name__}
    return out


class PolicyServer:
    def __init__(self, policy: BasePolicy, faults: Faults, max_size: int, record_keys=None,
                 max_batch=None, latency_ms=0.0):
        self.policy = policy
        self.max_batch = max_batch  # None: one observation per request
        self.latency_s = latency_ms / 1e3
        self.faults = faults
        self.max_size = max_size
        self.requests = 0  # requests received, all connections together
        self.record_keys = record_keys  # path: the first observation's keys are written there

    def metadata(self) -> dict:
        meta = self.policy.metadata()
        if self.max_batch is not None:
            meta["max_batch"] = self.max_batch
        if self.latency_s > 0:
            meta["simulated_latency_ms"] = self.latency_s * 1e3
        return meta

    def batch_of(self, obs: dict):
        """The observations of a batched request, or None for a single observation."""
        if "batch" not in obs:
            return None
        batch = obs["batch"]
        if self.max_batch is None:
            raise ValueError("a batched request, but this server answers one observation per "
                             "request (start it with --max-batch N)")
        if not isinstance(batch, list) or not batch or not all(isinstance(o, dict) for o in batch):
            raise ValueError("\"batch\" must be a non-empty list of observation maps")
        if len(batch) > self.max_batch:
            raise ValueError(f"a batch of {len(batch)} observations; this server takes at most "
                             f"{self.max_batch} (--max-batch)")
        return batch

    async def handler(self, websocket):
        logger.info("connection from %s", websocket.remote_address)
        await websocket.send(packb(self.metadata()))
        prev_total_ms = None
        while True:
            try:
                message = await websocket.recv()
                start = time.monotonic()
                index = self.requests
                self.requests += 1
                fault = self.faults.kind if self.faults.applies(index) else None
                if isinstance(message, str):
                    raise ValueError("expected a binary frame, got a text frame")
                obs = unpackb(message)
                unpacked = time.monotonic()
                if not isinstance(obs, dict):
                    raise ValueError(f"expected a map, got {type(obs).__name__}")
                batch = self.batch_of(obs)
                if self.record_keys is not None and index == 0:
                    tmp = pathlib.Path(str(self.record_keys) + ".tmp")
                    tmp.write_text(json.dumps(describe_observation(
                        obs if batch is None else batch[0]), indent=1))
                    tmp.replace(self.record_keys)
                if batch is None:
                    reply = self.policy.infer(obs)
                else:
                    reply = {"batch": self.policy.infer_batch(batch)}
                inferred = time.monotonic()
                if self.latency_s > 0:
                    await asyncio.sleep(max(0.0, self.latency_s - (inferred - start)))
                reply = await self.apply_fault(fault, reply, websocket)
                if reply is None:
                    return
                timing = {"infer_ms": (inferred - unpacked) * 1e3,
                          "unpack_ms": (unpacked - start) * 1e3}
                if prev_total_ms is not None:
                    timing["prev_total_ms"] = prev_total_ms
                reply["server_timing"] = timing
                reply["request_index"] = index
                await websocket.send(packb(reply))
                prev_total_ms = (time.monotonic() - start) * 1e3
            except websockets.exceptions.ConnectionClosed:
                return
            except Exception:
                logger.exception("request failed")
                await websocket.send(traceback.format_exc())
                await websocket.close(
                    code=1011, reason="Internal server error. Traceback included in previous frame.")
                return

    async def apply_fault(self, fault, reply, websocket):
        """The reply to send after `fault`, or None when no reply is to be sent."""
        if fault is None:
            return reply
        entries = reply.get("batch")
        if fault in ("batch-short", "entry-nan", "entry-missing") and entries is None:
            raise InjectedFault(f"injected fault {fault} needs a batched request")
        if fault == "batch-short":
            reply["batch"] = entries[:-1]
        elif fault == "entry-nan":
            entry = entries[min(self.faults.entry, len(entries) - 1)]
            entry["actions"] = entry["actions"].copy()
            entry["actions"].flat[0] = np.nan
        elif fault == "entry-missing":
            entries[min(self.faults.entry, len(entries) - 1)].pop("actions")
        elif fault == "nan":
            reply["actions"] = reply["actions"].copy()
            reply["actions"].flat[0] = np.nan
        elif fault == "bad-shape":
            reply["actions"] = np.zeros((3, 5), dtype=np.float32)
        elif fault == "text-error":
            raise InjectedFault("injected fault: text-error")
        elif fault == "hang":
            await websocket.wait_closed()  # never reply; end when the client goes away
            return None
        elif fault == "delay":
            await asyncio.sleep(self.faults.delay)
        elif fault == "close":
            await websocket.close(code=1000, reason="injected fault: close")
            return None
        return reply


async def serve(args):
    if args.startup_delay > 0:
        await asyncio.sleep(args.startup_delay)
    if not args.no_fast_unmask and use_fast_unmask():
        logger.info("unmasking frames with numpy (websockets has no C speedups)")
    policy = RoutedPolicy(args) if args.route else POLICIES[args.policy](args)
    server = PolicyServer(policy, Faults(args), args.max_size_mb << 20, args.record_keys,
                          args.max_batch, args.latency_ms)
    loop = asyncio.get_running_loop()
    stop = loop.create_future()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, lambda: stop.done() or stop.set_result(None))
    async with websockets.serve(
            server.handler, args.host, args.port,
            max_size=server.max_size,
            compression=None,  # openpi's choice: images do not deflate well, it costs time
            ping_interval=None,  # a client busy simulating does not answer pings
    ) as ws_server:
        port = ws_server.sockets[0].getsockname()[1]
        host = f"[{args.host}]" if ":" in args.host else args.host
        print(f"serve_policy: listening on ws://{host}:{port}", flush=True)
        await stop
    policy.close()
    if args.stats:
        tmp = pathlib.Path(args.stats + ".tmp")
        tmp.write_text(json.dumps(policy.stats(), indent=1) + "\n")
        tmp.replace(args.stats)


def parse_args(argv=None):
    p = argparse.ArgumentParser(
        description="Serve a reference policy over openpi's websocket protocol.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="""testing aids (--fault KIND applies to requests --fault-after .. +--fault-count,
numbered from 0 across all connections):
  nan         the first action entry is NaN
  bad-shape   actions of shape (3, 5)
  text-error  the request raises: a text frame with the traceback, then close (code 1011)
  hang        never reply (the handler ends when the client disconnects)
  delay       reply after --fault-delay seconds
  close       close the connection (code 1000) instead of replying
  batch-short a batched reply with one entry fewer than the request had
  entry-nan   entry --fault-entry of a batched reply has a NaN action
  entry-missing  entry --fault-entry of a batched reply has no "actions"
Every reply carries "request_index", the request's number.""")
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
    p.add_argument("--no-fast-unmask", action="store_true",
                   help="keep websockets' pure-Python frame unmasking (see use_fast_unmask)")
    p.add_argument("--startup-delay", type=float, default=0.0,
                   help="testing aid: seconds to wait before listening")
    p.add_argument("--fault", choices=FAULTS, default=None, help="testing aid (see below)")
    p.add_argument("--fault-after", type=int, default=0, metavar="N",
                   help="testing aid: the first N requests are answered normally")
    p.add_argument("--fault-count", type=int, default=0, metavar="M",
                   help="testing aid: the fault hits M requests (0: all from then on)")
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
    if args.latency_ms < 0:
        p.error("--latency-ms must not be negative")
    if args.route and (args.policy not in ("bc", "dp") or args.checkpoint is not None):
        p.error("--route serves bc or dp checkpoints, one per task, instead of --checkpoint")
    return args


def main(argv=None):
    args = parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        stream=sys.stderr, format="serve_policy: %(levelname)s: %(message)s")
    asyncio.run(serve(args))


if __name__ == "__main__":
    main()
