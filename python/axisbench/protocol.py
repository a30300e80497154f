"""The wire format of openpi's websocket policy protocol (DESIGN.md, "Wire protocol"): msgpack
messages whose numpy arrays travel as maps with bin keys b"__ndarray__" -> True, b"data",
b"dtype", b"shape". The one Python implementation: the reference server, the soak tool and the
codec's cross-language test use it."""

import math

import msgpack
import numpy as np

# Dtype kinds that have no raw-bytes form: void (structured), object, complex.
_UNSUPPORTED_KINDS = ("V", "O", "c")


def _encode_numpy(obj):
    """msgpack `default` hook: numpy arrays and scalars as maps with bin keys."""
    if isinstance(obj, (np.ndarray, np.generic)) and obj.dtype.kind in _UNSUPPORTED_KINDS:
        raise ValueError(f"cannot send numpy dtype {obj.dtype}")
    if isinstance(obj, np.ndarray):
        return {
            b"__ndarray__": True,
            b"data": obj.tobytes(order="C"),
            b"dtype": obj.dtype.str,
            b"shape": list(obj.shape),
        }
    if isinstance(obj, np.generic):
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    raise TypeError(f"cannot send a {type(obj).__name__}")


def _get(obj, key):
    """obj[key] for a map whose keys may be bytes (numpy's convention) or str."""
    if key in obj:
        return obj[key]
    return obj[key.decode()]


def _decode_numpy(obj):
    """msgpack `object_hook`: the inverse of _encode_numpy, strict about sizes."""
    if b"__ndarray__" in obj or "__ndarray__" in obj:
        dtype = np.dtype(_get(obj, b"dtype"))
        if dtype.kind in _UNSUPPORTED_KINDS:
            raise ValueError(f"unsupported ndarray dtype {dtype.str}")
        shape = tuple(_get(obj, b"shape"))
        data = _get(obj, b"data")
        needed = math.prod(shape) * dtype.itemsize
        if len(data) != needed:
            raise ValueError(
                f"ndarray data holds {len(data)} bytes, shape {list(shape)} of {dtype.str} "
                f"needs {needed}")
        return np.ndarray(buffer=data, dtype=dtype, shape=shape)
    if b"__npgeneric__" in obj or "__npgeneric__" in obj:
        return np.dtype(_get(obj, b"dtype")).type(_get(obj, b"data"))
    return obj


def packb(obj) -> bytes:
    """Encodes a message (dicts, lists, str, bytes, numbers, numpy arrays) as msgpack."""
    return msgpack.packb(obj, default=_encode_numpy, use_bin_type=True)


def unpackb(data: bytes):
    """Decodes a msgpack message; arrays come back as read-only numpy arrays (no copy)."""
    return msgpack.unpackb(data, object_hook=_decode_numpy, raw=False)
