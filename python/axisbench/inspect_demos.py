"""Check and summarise an axisbench demonstration file (HDF5, LIBERO/robomimic layout).

    inspect_demos.py demos.hdf5 [--json] [--views agentview,eye_in_hand] [--cues NAME,...]

Checks every key DESIGN.md documents ("Demonstrations") for presence, shape and dtype: data's
env_args (a JSON string) and total, each demo_<k>'s num_samples / seed / success attributes,
actions (T,7) float32, states (T,S) float64 with one S for the file, rewards and dones (T,)
uint8, and under obs/ ee_pos (T,3), ee_ori (T,3), gripper_states (T,2), joint_states (T,6)
float64 plus, for each view, <view>_rgb and <view>_axis_cue (T,H,W,3) uint8 RGB chunked one
frame per chunk with gzip, <view>_intrinsics (T,3,3) and <view>_extrinsics (T,4,4) float64
(K's last row 0 0 1, T_cw's 0 0 0 1). num_samples must match every dataset's first dimension
and data/total their sum. Other obs keys are listed, not errors.

Cues: data's `cues` attribute (a JSON list of cue configurations, each with name, type and the
format the harness recorded: dtype, channels, kind; cue_format.py) names the recorded cues; each
must be present for every view as <view>_<name> of shape (T,H,W,channels) and that dtype, chunked
one frame per chunk with gzip and of the view's RGB size, except a cue with its own resolution
(`size_px` > 0 in its configuration), which must be (T,size_px,size_px,channels); rays (kind
"rays") must hold unit directions and moments orthogonal to them (checked on the first frame).
Entries without a format (files of older versions) have the formats their types had then.
Without the attribute (files older still), <view>_axis_cue is required. --cues requires the
named cues in addition. A demo's azimuth_offset_deg attribute, when present, must
be one of env_args' azimuths_deg.

Prints a summary (demos, successes, steps min/mean/max, keys), or with --json one JSON object.
Exit status: 0 when the file passes, 1 when it has problems, 2 for bad usage or a file that
cannot be opened as HDF5. Runs with Debian's /usr/bin/python3 (h5py, numpy).
"""

import argparse
import json
import re
import sys

import h5py
import numpy as np

from axisbench import cue_format

DEFAULT_VIEWS = ("agentview", "eye_in_hand")
PROPRIO = {"ee_pos": (3,), "ee_ori": (3,), "gripper_states": (2,), "joint_states": (6,)}
ACTION_SIZE = 7
DEMO_NAME = re.compile(r"^demo_(\d+)$")
PLUCKER_TOL = 1e-5  # |d| - 1 and d . m of float32 rays, unitless / metres


def _dtype_name(dset):
    return np.dtype(dset.dtype).name


def _shape_text(shape):
    return "(" + ",".join("T" if i == 0 else str(s) for i, s in enumerate(shape)) + ")"


def _check_dataset(problems, group, key, where, samples, frame_shape, dtype):
    """Checks group[key] is a dataset of shape (samples, *frame_shape) and dtype; returns it."""
    if key not in group:
        problems.append(f"{where}/{key}: missing")
        return None
    dset = group[key]
    if not isinstance(dset, h5py.Dataset):
        problems.append(f"{where}/{key}: not a dataset")
        return None
    if frame_shape is not None and dset.shape[1:] != tuple(frame_shape):
        problems.append(f"{where}/{key}: shape {dset.shape}, expected "
                        f"{_shape_text((samples,) + tuple(frame_shape))}")
    if not dset.shape or dset.shape[0] != samples:
        problems.append(f"{where}/{key}: {dset.shape[0] if dset.shape else 'no'} rows, "
                        f"num_samples is {samples}")
    if _dtype_name(dset) != dtype:
        problems.append(f"{where}/{key}: dtype {_dtype_name(dset)}, expected {dtype}")
    return dset


def _check_frames(problems, group, key, where, samples, dtype, channels, what):
    """A (T,H,W,channels) dataset of dtype, one frame per gzip chunk; returns it or None."""
    dset = _check_dataset(problems, group, key, where, samples, None, dtype)
    if dset is None:
        return None
    if dset.ndim != 4 or dset.shape[3] != channels:
        problems.append(f"{where}/{key}: shape {dset.shape}, expected (T,H,W,{channels}) {what}")
        return None
    if dset.chunks is None or dset.chunks != (1,) + dset.shape[1:]:
        problems.append(f"{where}/{key}: chunks {dset.chunks}, expected one frame per chunk")
    if dset.compression != "gzip":
        problems.append(f"{where}/{key}: compression {dset.compression}, expected gzip")
    return dset


def _check_image(problems, group, key, where, samples):
    dset = _check_frames(problems, group, key, where, samples, "uint8", 3, "RGB")
    return None if dset is None else dset.shape[1:3]


def _check_cue(problems, group, key, where, samples, fmt):
    """A cue's frames as its recorded format says: (T, H, W, channels) of its dtype; rays also
    with unit directions and moments orthogonal to them (first frame)."""
    what = "RGB" if fmt["dtype"] == "uint8" and fmt["channels"] == 3 else fmt["dtype"]
    dset = _check_frames(problems, group, key, where, samples, fmt["dtype"], fmt["channels"], what)
    if dset is None:
        return None
    if fmt["kind"] == "rays" and fmt["channels"] == 6 and dset.shape[0] > 0:
        frame = np.asarray(dset[0], dtype=np.float64)
        d, m = frame[..., :3], frame[..., 3:]
        if not np.allclose(np.linalg.norm(d, axis=-1), 1.0, atol=PLUCKER_TOL):
            problems.append(f"{where}/{key}: ray directions are not unit vectors")
        if not np.allclose(np.sum(d * m, axis=-1), 0.0, atol=PLUCKER_TOL * 10):
            problems.append(f"{where}/{key}: moments are not orthogonal to the directions")
    return dset.shape[1:3]


def _check_matrices(problems, group, key, where, samples, n, last_row):
    dset = _check_dataset(problems, group, key, where, samples, (n, n), "float64")
    if dset is None or dset.shape[1:] != (n, n) or dset.shape[0] == 0:
        return
    rows = np.asarray(dset[:, n - 1, :])
    if not np.allclose(rows, np.asarray(last_row, dtype=np.float64)[None, :]):
        problems.append(f"{where}/{key}: last row is not {list(last_row)} in every step")


def _attr(group, name):
    value = group.attrs.get(name)
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    return value


def _check_demo(problems, demo, where, views, summary, cues, azimuths):
    """Checks one demo group; returns its num_samples or None."""
    samples = _attr(demo, "num_samples")
    if samples is None:
        problems.append(f"{where}: attribute num_samples missing (an interrupted write?)")
        return None
    if not isinstance(samples, (int, np.integer)) or samples < 1:
        problems.append(f"{where}: num_samples {samples!r} is not a positive integer")
        return None
    samples = int(samples)
    for name in ("seed", "success"):
        if name not in demo.attrs:
            problems.append(f"{where}: attribute {name} missing")
    success = _attr(demo, "success")
    if success is not None and not isinstance(success, (bool, np.bool_, int, np.integer)):
        problems.append(f"{where}: success {success!r} is not a bool")
    summary["successes"] += bool(success)
    azimuth = _attr(demo, "azimuth_offset_deg")
    if azimuth is not None:
        if not isinstance(azimuth, (float, np.floating)):
            problems.append(f"{where}: azimuth_offset_deg {azimuth!r} is not a float")
        elif azimuths is not None and not any(abs(azimuth - a) < 1e-9 for a in azimuths):
            problems.append(f"{where}: azimuth_offset_deg {azimuth} is not one of env_args' "
                            f"azimuths_deg {azimuths}")
        else:
            summary["azimuths"][float(azimuth)] = summary["azimuths"].get(float(azimuth), 0) + 1

    _check_dataset(problems, demo, "actions", where, samples, (ACTION_SIZE,), "float32")
    states = _check_dataset(problems, demo, "states", where, samples, None, "float64")
    if states is not None:
        if states.ndim != 2 or states.shape[1] < 1:
            problems.append(f"{where}/states: shape {states.shape}, expected (T,S)")
        else:
            summary["state_sizes"].add(states.shape[1])
    for key in ("rewards", "dones"):
        _check_dataset(problems, demo, key, where, samples, (), "uint8")

    if "obs" not in demo or not isinstance(demo["obs"], h5py.Group):
        problems.append(f"{where}/obs: missing group")
        return samples
    obs = demo["obs"]
    ow = where + "/obs"
    expected = set(PROPRIO)
    for key, shape in PROPRIO.items():
        _check_dataset(problems, obs, key, ow, samples, shape, "float64")
    for view in views:
        key = f"{view}_rgb"
        expected.add(key)
        rgb_size = _check_image(problems, obs, key, ow, samples)
        if rgb_size is not None:
            summary["image_sizes"].setdefault(key, set()).add(tuple(rgb_size))
        for name, _, fmt, own_size in cues:
            key = f"{view}_{name}"
            expected.add(key)
            size = _check_cue(problems, obs, key, ow, samples, fmt)
            if size is None:
                continue
            summary["image_sizes"].setdefault(key, set()).add(tuple(size))
            if own_size:
                if tuple(size) != (own_size, own_size):
                    problems.append(f"{ow}/{key}: {tuple(size)}, but its size_px is {own_size}")
            elif rgb_size is not None and tuple(size) != tuple(rgb_size):
                problems.append(f"{ow}: {view}_rgb is {tuple(rgb_size)} but {key} is "
                                f"{tuple(size)}")
        expected.update({f"{view}_intrinsics", f"{view}_extrinsics"})
        _check_matrices(problems, obs, f"{view}_intrinsics", ow, samples, 3, (0, 0, 1))
        _check_matrices(problems, obs, f"{view}_extrinsics", ow, samples, 4, (0, 0, 0, 1))
    summary["extra_obs"].update(set(obs.keys()) - expected)
    return samples


def _keys_of(demo):
    """Dataset paths under a demo with shape (T first) and dtype, for the summary."""
    out = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            out[name] = {"shape": _shape_text(obj.shape), "dtype": _dtype_name(obj)}

    demo.visititems(visit)
    return dict(sorted(out.items()))


def _cue_list(problems, data, required):
    """(name, type, format, size_px) of the cues the file must hold: data's cues attribute (or
    the legacy axis_cue) plus `required` names; format as cue_format.cue_format reads it from the
    entry; size_px is the cue's own square resolution, 0 for the view's."""
    text = _attr(data, "cues")
    cues = []
    if text is None:
        cues.append(("axis_cue", "axis", cue_format.cue_format({"type": "axis"}), 0))
    else:
        if isinstance(text, bytes):
            text = text.decode("utf-8")
        try:
            listed = json.loads(text)
            cues = [(str(c["name"]), str(c["type"]), cue_format.cue_format(c),
                     cue_format.own_size(c)) for c in listed]
        except (TypeError, ValueError, KeyError, AttributeError) as e:
            problems.append(f"data: attribute cues is not a JSON list of {{name, type, format}} "
                            f"({e})")
    names = {c[0] for c in cues}
    for name in required:
        if name not in names:
            problems.append(f"data: cue '{name}' asked for but not in the cues attribute" +
                            (" (the file has none: it predates the attribute)" if text is None
                             else ""))
    return cues


def inspect(path, views=DEFAULT_VIEWS, required_cues=()):
    """Returns the report of one file as a dict (see main for the fields)."""
    problems = []
    summary = {"successes": 0, "state_sizes": set(), "image_sizes": {}, "extra_obs": set(),
               "azimuths": {}}
    report = {"file": str(path), "ok": False, "problems": problems, "num_demos": 0,
              "num_success": 0, "total": None, "samples": 0, "steps": None,
              "env_args": None, "state_size": None, "image_sizes": {}, "keys": {},
              "extra_obs": [], "cues": [], "azimuths": {}}
    with h5py.File(path, "r") as f:
        if "data" not in f or not isinstance(f["data"], h5py.Group):
            problems.append("data: missing group")
            return report
        data = f["data"]
        env_args = _attr(data, "env_args")
        if env_args is None:
            problems.append("data: attribute env_args missing")
        else:
            if isinstance(env_args, bytes):
                env_args = env_args.decode("utf-8")
            try:
                report["env_args"] = json.loads(env_args)
            except (TypeError, ValueError) as e:
                problems.append(f"data: env_args is not a JSON string ({e})")
        cues = _cue_list(problems, data, required_cues)
        report["cues"] = [{"name": n, "type": t, "format": f, **({"size_px": z} if z else {})}
                          for n, t, f, z in cues]
        azimuths = None
        if isinstance(report["env_args"], dict) and "azimuths_deg" in report["env_args"]:
            azimuths = [float(a) for a in report["env_args"]["azimuths_deg"]]
        total = _attr(data, "total")
        if total is None:
            problems.append("data: attribute total missing")
        else:
            report["total"] = int(total)

        indices = []
        for key in data.keys():
            m = DEMO_NAME.match(key)
            if m:
                indices.append(int(m.group(1)))
            elif key != "mask":
                problems.append(f"data/{key}: not a demo_<k> group")
        indices.sort()
        if indices != list(range(len(indices))):
            problems.append(f"data: demos are not demo_0 .. demo_{len(indices) - 1}")
        steps = []
        for k in indices:
            samples = _check_demo(problems, data[f"demo_{k}"], f"data/demo_{k}", views, summary,
                                  cues, azimuths)
            if samples is not None:
                steps.append(samples)
        report["num_demos"] = len(indices)
        report["num_success"] = summary["successes"]
        report["samples"] = sum(steps)
        if steps:
            report["steps"] = {"min": min(steps), "mean": float(np.mean(steps)),
                               "max": max(steps)}
        if report["total"] is not None and report["total"] != report["samples"]:
            problems.append(f"data: total is {report['total']} but the demos hold "
                            f"{report['samples']} samples")
        if len(summary["state_sizes"]) > 1:
            problems.append(f"states: sizes differ between demos: {sorted(summary['state_sizes'])}")
        if summary["state_sizes"]:
            report["state_size"] = min(summary["state_sizes"])
        report["image_sizes"] = {k: sorted(list(s) for s in v)
                                 for k, v in sorted(summary["image_sizes"].items())}
        report["extra_obs"] = sorted(summary["extra_obs"])
        report["azimuths"] = {f"{a:g}": n for a, n in sorted(summary["azimuths"].items())}
        if indices:
            report["keys"] = _keys_of(data[f"demo_{indices[0]}"])
        if not indices:
            problems.append("data: no demos")
    report["ok"] = not problems
    return report


def format_text(report):
    lines = [f"{report['file']}: {report['num_demos']} demos "
             f"({report['num_success']} successful), {report['samples']} samples"]
    if report["steps"]:
        s = report["steps"]
        lines.append(f"steps per demo: min {s['min']}, mean {s['mean']:.1f}, max {s['max']}")
    env = report["env_args"]
    if isinstance(env, dict):
        lines.append("env_args: " + ", ".join(f"{k}" for k in sorted(env)))
    if report["keys"]:
        lines.append("keys (demo_0):")
        lines += [f"  {k:32s} {v['shape']:16s} {v['dtype']}" for k, v in report["keys"].items()]
    if report["cues"]:
        lines.append("cues: " + ", ".join(f"{c['name']} ({c['type']})" for c in report["cues"]))
    if report["azimuths"]:
        lines.append("demos per azimuth offset (deg): " +
                     ", ".join(f"{a}: {n}" for a, n in report["azimuths"].items()))
    if report["extra_obs"]:
        lines.append("extra obs keys: " + ", ".join(report["extra_obs"]))
    if report["problems"]:
        lines.append(f"{len(report['problems'])} problem(s):")
        lines += [f"  {p}" for p in report["problems"]]
    else:
        lines.append("OK: every documented key has the documented shape and dtype")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", help="an HDF5 demonstration file")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--views", default=",".join(DEFAULT_VIEWS),
                        help="camera views whose images and cameras must be present "
                             "(comma-separated; default %(default)s; empty for none)")
    parser.add_argument("--cues", default="",
                        help="cues that must be present besides those the file lists "
                             "(comma-separated names)")
    args = parser.parse_args(argv)
    views = tuple(v for v in args.views.split(",") if v)
    required = tuple(c for c in args.cues.split(",") if c)
    try:
        report = inspect(args.file, views, required)
    except OSError as e:
        print(f"inspect_demos.py: {args.file}: cannot open as HDF5: {e}", file=sys.stderr)
        return 2
    print(json.dumps(report, indent=2) if args.json else format_text(report))
    return 0 if report["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
