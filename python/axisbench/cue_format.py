"""What a recorded cue holds, as the harness says: each entry of a demonstration file's
data `cues` attribute (and of `axisbench cues` output) carries its output format,
{"dtype": "uint8" | "float32", "channels": n, "kind": "image" | "overlay" | "rays"}, written by
the cue's row of the C++ cue-type table (include/axisbench/cue/cue_type.hpp). Readers take it
from there; only files recorded before the format was written (no "format" key) fall back to
what their built-in types meant then."""

KINDS = ("image", "overlay", "rays")  # beside the RGB; replaces the RGB; [d, c x d] per pixel
DTYPES = ("uint8", "float32")

# The formats of the built-in types in files written before entries carried their format.
_LEGACY = {"plucker": {"dtype": "float32", "channels": 6, "kind": "rays"},
           "overlay": {"dtype": "uint8", "channels": 3, "kind": "overlay"},
           "image": {"dtype": "uint8", "channels": 3, "kind": "image"}}


def cue_format(entry: dict) -> dict:
    """The format of one `cues` attribute entry. ValueError for a malformed format."""
    fmt = entry.get("format")
    if fmt is None:
        if entry.get("type") == "plucker":
            return dict(_LEGACY["plucker"])
        if entry.get("type") == "axis" and entry.get("inject") == "overlay":
            return dict(_LEGACY["overlay"])
        return dict(_LEGACY["image"])
    if not isinstance(fmt, dict) or fmt.get("dtype") not in DTYPES or \
            fmt.get("kind") not in KINDS or not isinstance(fmt.get("channels"), int) or \
            fmt["channels"] < 1:
        raise ValueError(f"cue '{entry.get('name')}': format {fmt!r} is not "
                         f"{{dtype: {'|'.join(DTYPES)}, channels: n >= 1, kind: {'|'.join(KINDS)}}}")
    return {"dtype": fmt["dtype"], "channels": fmt["channels"], "kind": fmt["kind"]}


def own_size(entry: dict) -> int:
    """The cue's own square resolution in pixels (a plucker cue's size_px), 0: the view's."""
    return int(entry.get("size_px", 0) or 0)
