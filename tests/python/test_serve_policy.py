"""scripts/serve_policy.py (axisbench.serve): its msgpack-numpy helpers and the server, driven
by a websockets client. Run with /usr/bin/python3 -m pytest (Debian's numpy, msgpack, websockets)."""

import asyncio
import contextlib
import json
import os
import pathlib
import select
import subprocess
import sys
import time

import msgpack
import numpy as np
import pytest
import websockets

from axisbench import protocol  # noqa: E402
from axisbench.serve import faults, server as serve_server  # noqa: E402
from conftest import ROOT, SCRIPTS  # noqa: E402

SCRIPT = SCRIPTS / "serve_policy.py"

STARTUP_TIMEOUT_S = 30.0
REPLY_TIMEOUT_S = 10.0


# ---------------------------------------------------------------------------- codec helpers

@pytest.mark.parametrize("dtype", ["|u1", "|b1", "<i4", "<i8", "<f4", "<f8"])
@pytest.mark.parametrize("shape", [(), (5,), (3, 4), (2, 3, 4), (2, 1, 3, 2), (0, 7)])
def test_arrays_round_trip(dtype, shape):
    rng = np.random.default_rng(0)
    a = np.asarray(rng.normal(size=shape) * 100).astype(np.dtype(dtype))
    b = protocol.unpackb(protocol.packb({"a": a}))["a"]
    assert b.dtype == a.dtype and b.shape == a.shape
    assert np.array_equal(a, b)


def test_messages_round_trip():
    msg = {"prompt": "pick", "n": -3, "x": 0.25, "none": None, "flag": True, "raw": b"\x00\xff",
           "nested": {"list": [1, "two", np.arange(3, dtype=np.float32)]},
           "scalar": np.float32(1.5), "non_contiguous": np.arange(12).reshape(3, 4).T}
    out = protocol.unpackb(protocol.packb(msg))
    assert out["prompt"] == "pick" and out["n"] == -3 and out["x"] == 0.25
    assert out["none"] is None and out["flag"] is True and out["raw"] == b"\x00\xff"
    assert np.array_equal(out["nested"]["list"][2], np.arange(3, dtype=np.float32))
    assert out["scalar"] == np.float32(1.5) and out["scalar"].dtype == np.float32
    assert np.array_equal(out["non_contiguous"], np.arange(12).reshape(3, 4).T)


def test_arrays_are_maps_with_bin_keys():
    raw = msgpack.unpackb(protocol.packb(np.zeros((2, 3), dtype=np.float32)), raw=False)
    assert set(raw) == {b"__ndarray__", b"data", b"dtype", b"shape"}
    assert raw[b"__ndarray__"] is True and raw[b"dtype"] == "<f4" and raw[b"shape"] == [2, 3]
    assert raw[b"data"] == bytes(24)


def test_str_keys_are_accepted():
    msg = msgpack.packb({"__ndarray__": True, "data": b"\x01\x02", "dtype": "|u1", "shape": [2]})
    assert np.array_equal(protocol.unpackb(msg), np.array([1, 2], dtype=np.uint8))


def test_size_mismatch_and_bad_dtypes_are_refused():
    forged = msgpack.packb({b"__ndarray__": True, b"data": bytes(100), b"dtype": "<f4",
                            b"shape": [2, 3]})
    with pytest.raises(ValueError, match=r"data holds 100 bytes, shape \[2, 3\] of <f4 needs 24"):
        protocol.unpackb(forged)
    with pytest.raises(ValueError, match="cannot send numpy dtype"):
        protocol.packb(np.zeros(2, dtype=object))
    with pytest.raises(TypeError, match="cannot send a set"):
        protocol.packb({1, 2})


# ---------------------------------------------------------------------------- server

@contextlib.contextmanager
def server(*args):
    """Runs serve_policy.py on a free loopback port; yields its ws:// url."""
    proc = subprocess.Popen(["/usr/bin/python3", str(SCRIPT), "--port", "0", *args],
                            stdout=subprocess.PIPE, text=True)
    try:
        ready, _, _ = select.select([proc.stdout], [], [], STARTUP_TIMEOUT_S)
        assert ready, "serve_policy.py printed no address"
        line = proc.stdout.readline()
        assert line.startswith("serve_policy: listening on ws://"), line
        yield line.split()[-1]
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def observation():
    img = np.zeros((256, 256, 3), dtype=np.uint8)
    return {"observation/image": img, "observation/wrist_image": img,
            "observation/image_axis_cue": img, "observation/wrist_image_axis_cue": img,
            "observation/state": np.zeros(8, dtype=np.float32), "prompt": "pick up the bowl"}


async def query(url, n=1, message=None):
    """Metadata and n replies (or frames) from one connection."""
    async with websockets.connect(url, max_size=None, compression=None) as ws:
        metadata = protocol.unpackb(await asyncio.wait_for(ws.recv(), REPLY_TIMEOUT_S))
        replies = []
        for _ in range(n):
            await ws.send(protocol.packb(observation()) if message is None else message)
            frame = await asyncio.wait_for(ws.recv(), REPLY_TIMEOUT_S)
            replies.append(frame if isinstance(frame, str) else protocol.unpackb(frame))
        return metadata, replies, ws


def test_zero_policy_replies_with_zero_actions():
    with server("--policy", "zero") as url:
        metadata, replies, _ = asyncio.run(query(url, n=2))
    assert metadata["policy"] == "zero" and metadata["action_dim"] == 7
    a = replies[0]["actions"]
    assert a.dtype == np.float32 and a.shape == (7,) and not a.any()
    assert set(replies[0]["server_timing"]) >= {"infer_ms", "unpack_ms"}
    assert "prev_total_ms" in replies[1]["server_timing"]
    assert [r["request_index"] for r in replies] == [0, 1]


def test_noise_policy_is_chunked_and_seeded():
    with server("--policy", "noise", "--seed", "5", "--chunk", "4") as url:
        _, first, _ = asyncio.run(query(url, n=2))
    with server("--policy", "noise", "--seed", "5", "--chunk", "4") as url:
        _, again, _ = asyncio.run(query(url, n=2))
    a = first[0]["actions"]
    assert a.shape == (4, 7) and a.dtype == np.float32
    assert np.all(np.abs(a[:, -1]) <= 1.0)
    assert not np.array_equal(first[0]["actions"], first[1]["actions"])
    for x, y in zip(first, again):
        assert np.array_equal(x["actions"], y["actions"])


def test_error_sends_the_traceback_as_text_then_closes():
    with server("--policy", "zero") as url:
        _, replies, ws = asyncio.run(query(url, message=b"\xc1"))  # 0xc1: never valid msgpack
    assert isinstance(replies[0], str) and "Traceback" in replies[0]
    assert ws.close_code == 1011


def test_faults_for_testing():
    with server("--policy", "zero", "--fault", "bad-shape", "--fault-after", "1") as url:
        _, replies, _ = asyncio.run(query(url, n=2))
    assert replies[0]["actions"].shape == (7,) and replies[1]["actions"].shape == (3, 5)
    with server("--policy", "zero", "--fault", "nan") as url:
        _, replies, _ = asyncio.run(query(url))
    assert np.isnan(replies[0]["actions"][0])


def test_fault_every_hits_every_kth_request_and_logs_each_hit(tmp_path):
    log = tmp_path / "faults.jsonl"
    with server("--policy", "zero", "--fault", "nan", "--fault-after", "1", "--fault-every", "2",
                "--fault-count", "2", "--fault-log", str(log)) as url:
        _, replies, _ = asyncio.run(query(url, n=7))
    hit = [bool(np.isnan(r["actions"][0])) for r in replies]
    assert hit == [False, True, False, True, False, False, False], hit
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    # observation() carries no "observation/episode": the hit is logged with None.
    assert lines == [{"request_index": 1, "fault": "nan", "episodes": [None]},
                     {"request_index": 3, "fault": "nan", "episodes": [None]}], lines


def test_help_documents_the_testing_aids():
    out = subprocess.run(["/usr/bin/python3", str(SCRIPT), "--help"], capture_output=True,
                         text=True, check=True).stdout
    for fault in faults.FAULTS:
        assert fault in out


@pytest.mark.parametrize("n", [0, 1, 3, 4, 5, 1000, 787461])
def test_numpy_unmask_matches_websockets(n):
    from websockets.utils import apply_mask
    data = bytes((i * 7 + 3) % 256 for i in range(n))
    mask = b"\x12\x34\xab\xcd"
    assert serve_server._numpy_apply_mask(data, mask) == apply_mask(data, mask)
