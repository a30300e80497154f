#!/usr/bin/python3
"""Python side of codec_python_test.cpp.

Usage: codec_helper.py REQUEST OUT_DIR
Decodes REQUEST (written by the C++ encoder) with serve_policy.py's msgpack-numpy helpers,
checks every value against what the C++ test wrote, and writes to OUT_DIR:
  echo.bin    the decoded message encoded again (must equal REQUEST byte for byte),
  made.bin    a message built here (arrays of several dtypes and ranks, numpy scalars, ...),
  forged.bin  an ndarray with bin keys whose data does not match its shape.
Exits 1 with the reason on stderr when a check fails.
"""

import math
import os
import pathlib
import site
import sys

import msgpack
import numpy as np

ROOT = pathlib.Path(os.environ.get("AXISBENCH_ROOT") or pathlib.Path(__file__).parents[2])
site.addsitedir(str(ROOT / "python"))  # the axisbench package
from axisbench import protocol  # noqa: E402


def fail(what):
    print(f"codec_helper: {what}", file=sys.stderr)
    sys.exit(1)


def expect_array(obj, key, expected):
    got = obj.get(key)
    if not isinstance(got, np.ndarray):
        fail(f"{key}: expected an ndarray, got {type(got).__name__}")
    if got.dtype != expected.dtype or got.shape != expected.shape:
        fail(f"{key}: got {got.dtype.str} {got.shape}, expected {expected.dtype.str} "
             f"{expected.shape}")
    if not np.array_equal(got, expected):
        fail(f"{key}: values differ: {got.ravel()[:8]} vs {expected.ravel()[:8]}")


def check_request(obj):
    # Mirrors ArrayMessage() and MixedMessage() in codec_test.cpp / codec_python_test.cpp.
    shapes = [(5,), (3, 4), (2, 3, 4), (2, 2, 3, 3)]
    for k, shape in enumerate(shapes):
        n = math.prod(shape)
        i = np.arange(n, dtype=np.float64)
        d = f"{len(shape)}d"
        expect_array(obj, "u8_" + d, ((np.arange(n) * 37 + k) % 256).astype(np.uint8).reshape(shape))
        expect_array(obj, "f4_" + d, (i * 0.37 - 3.0).astype(np.float32).reshape(shape))
        expect_array(obj, "f8_" + d, (i * (1.0 / 3.0) - 3.0).reshape(shape))
    expected = {
        "prompt": "pick up the bowl",
        "long_string": "x" * 300,
        "empty": "",
        "nil": None,
        "yes": True,
        "no": False,
        "ints": [0, 1, -1, 127, 128, -33, 255, 65536, -70000, 1 << 40, -(1 << 63)],
        "floats": [0.5, -1e300, 1.0 / 3.0],
        "bytes": b"\x00\x01\x02\xff",
    }
    for key, value in expected.items():
        if obj.get(key) != value or type(obj.get(key)) is not type(value):
            fail(f"{key}: got {obj.get(key)!r}, expected {value!r}")
    nested = obj["nested"]
    if nested["inner"] != {"deep": [{"k": 1}, "s"]}:
        fail(f"nested.inner: got {nested['inner']!r}")
    expect_array(nested, "arr", np.array([2.5], dtype=np.float32))


def made():
    return {
        "f8_matrix": np.arange(6, dtype=np.float64).reshape(2, 3) / 7.0,
        "f4_vector": np.array([0.1, -2.5, 1e-7], dtype=np.float32),
        "u8_image": (np.arange(4 * 5 * 3) % 251).astype(np.uint8).reshape(4, 5, 3),
        "i4": np.array([-1, 2, 2**31 - 1], dtype=np.int32),
        "i8": np.array([[-(2**40), 3]], dtype=np.int64),
        "b1": np.array([True, False, True]),
        "zero_d": np.array(3.5),
        "empty": np.zeros((0, 7), dtype=np.float32),
        "scalar_f4": np.float32(0.25),
        "scalar_i8": np.int64(-7),
        "text": "h\u00e9llo",
        "nested": {"list": [1, "two", 3.5, None, True], "bytes": b"\x00\xff"},
    }


def main():
    request_path, out_dir = sys.argv[1], pathlib.Path(sys.argv[2])
    request = pathlib.Path(request_path).read_bytes()
    obj = protocol.unpackb(request)
    check_request(obj)
    (out_dir / "echo.bin").write_bytes(protocol.packb(obj))
    (out_dir / "made.bin").write_bytes(protocol.packb(made()))
    forged = {"bad": {b"__ndarray__": True, b"data": bytes(100), b"dtype": "<f4",
                      b"shape": [2, 3]}}
    (out_dir / "forged.bin").write_bytes(msgpack.packb(forged, use_bin_type=True))


if __name__ == "__main__":
    main()
