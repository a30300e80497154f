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
infer per entry) and reset() (axisbench.serve.policy); add one to
axisbench.serve.policies.POLICIES to serve it.

Run with Debian's interpreter (/usr/bin/python3: numpy, msgpack, websockets 10.4). On start
the server prints one line to stdout, "serve_policy: listening on ws://HOST:PORT" (with the
port the system chose for --port 0); logs go to stderr.
"""

import asyncio
import importlib
import json
import logging
import pathlib
import signal
import time
import traceback

import numpy as np
import websockets
import websockets.exceptions

from axisbench.protocol import packb, unpackb
from axisbench.serve.faults import Faults
from axisbench.serve.policies import make_policy
from axisbench.serve.policy import BasePolicy

logger = logging.getLogger("serve_policy")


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
                 max_batch=None, latency_ms=0.0, observation_keys=None):
        self.policy = policy
        self.observation_keys = observation_keys  # None: the policy's own, if it says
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
        if self.observation_keys is not None:
            meta["observation_keys"] = list(self.observation_keys)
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
                if fault is not None:
                    self.faults.record(fault, index, [obs] if batch is None else batch)
                reply = await self.faults.apply(fault, reply, websocket)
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


async def serve(args):
    if args.startup_delay > 0:
        await asyncio.sleep(args.startup_delay)
    if not args.no_fast_unmask and use_fast_unmask():
        logger.info("unmasking frames with numpy (websockets has no C speedups)")
    policy = make_policy(args)
    server = PolicyServer(policy, Faults(args), args.max_size_mb << 20, args.record_keys,
                          args.max_batch, args.latency_ms, args.observation_keys)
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
