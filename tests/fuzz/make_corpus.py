#!/usr/bin/python3
"""Writes tests/fuzz/corpus/: seed frames for scripts/fuzz.sh, valid and invalid policy replies,
metadata and observations in openpi's msgpack-numpy form (a few KB in all).

Usage: tests/fuzz/make_corpus.py [OUT_DIR]   (default: the corpus folder beside this script)
The files are committed; rerun only when adding seeds."""

import base64
import pathlib
import struct
import sys

import msgpack
import numpy as np


def nd(a, str_keys=False, **override):
    """An ndarray as openpi's msgpack_numpy writes it (bin keys), fields overridable."""
    a = np.ascontiguousarray(a)
    fields = {"__ndarray__": True, "data": a.tobytes(), "dtype": a.dtype.str, "shape": list(a.shape)}
    fields.update(override)
    return {(k if str_keys else k.encode()): v for k, v in fields.items()}


def pack(obj):
    return msgpack.packb(obj, use_bin_type=True)


def seeds():
    rng = np.random.default_rng(0)
    act7 = rng.normal(size=7).astype(np.float32)
    chunk = rng.normal(size=(4, 7))
    yield "reply_single_f4", pack({"actions": nd(act7)})
    yield "reply_chunk_f8", pack({"actions": nd(chunk), "server_timing": {"infer_ms": 1.5}})
    yield "reply_str_keys", pack({"actions": nd(act7, str_keys=True)})
    yield "reply_npgeneric", pack({"actions": nd(act7), "step": {b"__npgeneric__": True,
                                                                  b"data": 3, b"dtype": "<i8"}})
    yield "reply_nan", pack({"actions": nd(np.full(7, np.nan, dtype=np.float32))})
    yield "reply_inf", pack({"actions": nd(np.array([0, 0, np.inf, 0, 0, 0, 1], dtype=np.float64))})
    yield "metadata", pack({"policy": "zero", "chunk": 1, "version": "1", "none": None,
                            "flags": [True, False], "nested": {"a": [1, -2, 3.5, "s"]}})
    image = rng.integers(0, 255, size=(4, 4, 3), dtype=np.uint8)
    yield "observation", pack({"observation/image": nd(image),
                               "observation/state": nd(rng.normal(size=8).astype(np.float32)),
                               "observation/front_intrinsics": nd(np.eye(3, dtype=np.float32)),
                               "prompt": "pick up the bowl"})
    yield "dtypes", pack({d: nd(np.arange(3).astype(d)) for d in
                          ["|b1", "|u1", "|i1", "<u2", "<i2", "<u4", "<i4", "<u8", "<i8"]})
    # Integral floats: 1.8e19 is beyond int64, which msgpack-c's pack_double would write as uint64.
    yield "floats", pack([2.0, -3.0, 0.5, 1.8e19, -1e300, float("nan"), float("inf")])
    # What the fuzzer found: an array of float32s, one of which re-encoded as a uint64.
    yield "found_float_as_uint64", base64.b64decode("nsrGhMrKysrKysoA/xrKysrKZHR5cMpfZnVyX21zy/j4AADGbmcA")
    yield "ints", pack([0, 127, 128, -1, -33, 255, 65535, 65536, -70000, 2**40, -(2**63), 2**63 - 1])
    # Invalid replies and frames.
    yield "bad_size", pack({"actions": nd(act7, data=bytes(100))})
    yield "bad_dtype", pack({"actions": nd(act7, dtype="<c8")})
    yield "bad_shape_3x5", pack({"actions": nd(rng.normal(size=(3, 5)).astype(np.float32))})
    yield "bad_shape_negative", pack({"actions": nd(act7, shape=[-1, 7])})
    yield "bad_shape_overflow", pack({"actions": nd(act7, shape=[2**62, 2**62, 7])})
    yield "bad_shape_empty", pack({"actions": nd(np.zeros((0, 7), dtype=np.float32))})
    yield "bad_actions_int", pack({"actions": nd(np.arange(7, dtype=np.int32))})
    yield "bad_no_actions", pack({"action": nd(act7)})
    yield "bad_data_str", pack({"actions": nd(act7, data="abcd")})
    yield "bad_missing_shape", pack({"actions": {b"__ndarray__": True, b"data": b"", b"dtype": "<f4"}})
    yield "bad_int_key", pack({1: 2})
    yield "bad_duplicate_key", b"\x82\xa1a\x01\xc4\x01a\x02"
    yield "bad_ext", pack({"x": msgpack.ExtType(5, b"abc")})
    yield "bad_c1", b"\x81\xa1a\xc1"
    yield "bad_uint64", b"\xcf" + b"\xff" * 8
    yield "bad_truncated", pack({"actions": nd(chunk)})[:-9]
    yield "bad_trailing", pack({"actions": nd(act7)}) + b"\xc0"
    yield "bad_array32_forged", b"\xdd\xff\xff\xff\xff\x01"
    yield "bad_map32_forged", b"\xdf\x7f\xff\xff\xff" + b"\xc0" * 16
    # 32 nested containers, each declaring nearly the whole 4 KiB frame: a decoder that bounds
    # each count by the frame alone allocates 32 x 4000 objects (3 MB) before failing.
    yield "bad_nested_forged", (b"\xdc\x0f\xa0" * 32).ljust(4096, b"\xc0")
    yield "bad_bin32_forged", b"\x81\xa4data\xc6\x7f\xff\xff\xff" + bytes(8)
    yield "bad_str32_forged", b"\xdb" + struct.pack(">I", 1 << 30) + b"xyz"
    deep = 1
    for _ in range(40):
        deep = [deep]
    yield "bad_deep", pack(deep)


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(__file__).parent / "corpus"
    out.mkdir(parents=True, exist_ok=True)
    total = 0
    for name, data in seeds():
        (out / f"{name}.msgpack").write_bytes(data)
        total += len(data)
    print(f"make_corpus: {len(list(out.glob('*.msgpack')))} files, {total} bytes in {out}")


if __name__ == "__main__":
    main()
