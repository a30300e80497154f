"""scripts/inspect_demos.py on small files made here with h5py in the documented layout, then
spoiled one way at a time. Run with /usr/bin/python3 -m pytest (Debian's h5py and numpy).
The C++ side (io_test) runs the script on a file DemoWriter wrote."""

import json
import os
import pathlib
import subprocess
import sys

import h5py
import numpy as np
import pytest

from axisbench import inspect_demos  # noqa: E402
from conftest import ROOT, SCRIPTS  # noqa: E402

SCRIPT = SCRIPTS / "inspect_demos.py"

VIEWS = ("agentview", "eye_in_hand")
STATE_SIZE = 9
HEIGHT, WIDTH = 4, 6


def write_demo(data, k, steps, success=True):
    g = data.create_group(f"demo_{k}")
    g.attrs["seed"] = np.uint64(100 + k)
    g.attrs["success"] = np.bool_(success)
    g.create_dataset("actions", data=np.zeros((steps, 7), np.float32))
    g.create_dataset("states", data=np.zeros((steps, STATE_SIZE), np.float64))
    g.create_dataset("rewards", data=np.zeros(steps, np.uint8))
    g.create_dataset("dones", data=np.eye(1, steps, steps - 1, dtype=np.uint8)[0])
    obs = g.create_group("obs")
    for key, n in (("ee_pos", 3), ("ee_ori", 3), ("gripper_states", 2), ("joint_states", 6)):
        obs.create_dataset(key, data=np.zeros((steps, n)))
    for view in VIEWS:
        for kind in ("rgb", "axis_cue"):
            obs.create_dataset(f"{view}_{kind}", data=np.zeros((steps, HEIGHT, WIDTH, 3), np.uint8),
                               chunks=(1, HEIGHT, WIDTH, 3), compression="gzip")
        obs.create_dataset(f"{view}_intrinsics", data=np.tile(np.eye(3), (steps, 1, 1)))
        obs.create_dataset(f"{view}_extrinsics", data=np.tile(np.eye(4), (steps, 1, 1)))
    g.attrs["num_samples"] = np.int64(steps)


def make_file(path, steps=(5, 7, 3), successes=(True, True, False)):
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        data.attrs["env_args"] = json.dumps({"env_name": "pick_up_bowl", "seed": 0})
        data.attrs["total"] = np.int64(sum(steps))
        for k, (n, ok) in enumerate(zip(steps, successes)):
            write_demo(data, k, n, ok)
    return path


@pytest.fixture
def good(tmp_path):
    return make_file(tmp_path / "demos.hdf5")


def test_a_good_file_passes_with_its_summary(good):
    r = inspect_demos.inspect(good)
    assert r["problems"] == []
    assert r["ok"]
    assert r["num_demos"] == 3 and r["num_success"] == 2
    assert r["total"] == r["samples"] == 15
    assert r["steps"] == {"min": 3, "mean": 5.0, "max": 7}
    assert r["state_size"] == STATE_SIZE
    assert r["keys"]["actions"] == {"shape": "(T,7)", "dtype": "float32"}
    assert r["keys"]["obs/agentview_rgb"] == {"shape": f"(T,{HEIGHT},{WIDTH},3)", "dtype": "uint8"}
    assert r["image_sizes"]["eye_in_hand_axis_cue"] == [[HEIGHT, WIDTH]]
    assert r["env_args"]["env_name"] == "pick_up_bowl"


def spoil_and_inspect(path, spoil, views=VIEWS):
    with h5py.File(path, "r+") as f:
        spoil(f)
    return inspect_demos.inspect(path, views)


def replace(f, key, value, **kwargs):
    del f[key]
    f.create_dataset(key, data=value, **kwargs)


@pytest.mark.parametrize("spoil, expected", [
    (lambda f: f["data/demo_1/obs"].__delitem__("ee_pos"), "data/demo_1/obs/ee_pos: missing"),
    (lambda f: replace(f, "data/demo_0/actions", np.zeros((5, 7), np.float64)),
     "data/demo_0/actions: dtype float64, expected float32"),
    (lambda f: replace(f, "data/demo_0/actions", np.zeros((5, 6), np.float32)),
     "data/demo_0/actions: shape (5, 6), expected (T,7)"),
    (lambda f: f["data/demo_2"].attrs.__setitem__("num_samples", np.int64(4)),
     "data/demo_2/actions: 3 rows, num_samples is 4"),
    (lambda f: f["data"].attrs.__setitem__("total", np.int64(99)),
     "data: total is 99 but the demos hold 15 samples"),
    (lambda f: f["data/demo_0"].attrs.__delitem__("num_samples"),
     "data/demo_0: attribute num_samples missing"),
    (lambda f: replace(f, "data/demo_0/obs/agentview_rgb",
                       np.zeros((5, HEIGHT, WIDTH), np.uint8), chunks=(1, HEIGHT, WIDTH),
                       compression="gzip"),
     "data/demo_0/obs/agentview_rgb: shape (5, 4, 6), expected (T,H,W,3) RGB"),
    (lambda f: replace(f, "data/demo_0/obs/agentview_rgb",
                       np.zeros((5, HEIGHT, WIDTH, 3), np.float32), chunks=(1, HEIGHT, WIDTH, 3),
                       compression="gzip"),
     "data/demo_0/obs/agentview_rgb: dtype float32, expected uint8"),
    (lambda f: replace(f, "data/demo_0/obs/eye_in_hand_rgb",
                       np.zeros((5, HEIGHT, WIDTH, 3), np.uint8)),
     "data/demo_0/obs/eye_in_hand_rgb: chunks None, expected one frame per chunk"),
    (lambda f: replace(f, "data/demo_1/obs/agentview_extrinsics", np.zeros((7, 4, 4))),
     "data/demo_1/obs/agentview_extrinsics: last row is not [0, 0, 0, 1]"),
    (lambda f: replace(f, "data/demo_1/states", np.zeros((7, STATE_SIZE + 1))),
     "states: sizes differ between demos"),
    (lambda f: f.move("data/demo_2", "data/demo_5"), "data: demos are not demo_0 .. demo_2"),
    (lambda f: f["data"].attrs.__setitem__("env_args", "{not json"),
     "data: env_args is not a JSON string"),
])
def test_each_kind_of_problem_is_named(good, spoil, expected):
    r = spoil_and_inspect(good, spoil)
    assert not r["ok"]
    assert any(p.startswith(expected) for p in r["problems"]), r["problems"]


def test_views_select_which_cameras_are_required(good):
    def drop_wrist(f):
        for k in [k for k in f["data/demo_0/obs"] if k.startswith("eye_in_hand")]:
            del f["data/demo_0/obs"][k]
    assert not spoil_and_inspect(good, drop_wrist)["ok"]
    r = inspect_demos.inspect(good, ("agentview",))
    assert r["problems"] == []


def test_extra_obs_keys_are_listed_not_errors(good):
    r = spoil_and_inspect(good, lambda f: f["data/demo_0/obs"].create_dataset(
        "object_pose", data=np.zeros((5, 7))))
    assert r["ok"] and r["extra_obs"] == ["object_pose"]


def run_script(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True,
                          text=True, timeout=60)


def test_command_line_json_and_exit_codes(good, tmp_path):
    p = run_script(good, "--json")
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    assert r["ok"] and r["num_demos"] == 3
    p = run_script(good)
    assert p.returncode == 0 and "3 demos (2 successful), 15 samples" in p.stdout
    assert "steps per demo: min 3, mean 5.0, max 7" in p.stdout
    with h5py.File(good, "r+") as f:
        del f["data/demo_0/dones"]
    p = run_script(good)
    assert p.returncode == 1 and "data/demo_0/dones: missing" in p.stdout
    junk = tmp_path / "junk.hdf5"
    junk.write_text("not hdf5")
    p = run_script(junk)
    assert p.returncode == 2 and "cannot open as HDF5" in p.stderr


OWN_SIZE = 3  # size_px of the plucker cue with its own resolution, pixels


def plucker_frames(steps, height=HEIGHT, width=WIDTH):
    """Unit directions (not all equal) and their moments about a centre c: m = c x d."""
    d = np.zeros((steps, height, width, 3))
    d[..., 0] = np.linspace(-0.5, 0.5, width)[None, None, :]
    d[..., 2] = 1.0
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    m = np.cross(np.array([0.3, -0.2, 1.0]), d)
    return np.concatenate([d, m], axis=-1).astype(np.float32)


@pytest.fixture
def with_cues(tmp_path):
    path = make_file(tmp_path / "cues.hdf5")
    with h5py.File(path, "r+") as f:
        data = f["data"]
        data.attrs["cues"] = json.dumps([{"name": "axis_cue", "type": "axis"},
                                         {"name": "reticle", "type": "reticle"},
                                         {"name": "plucker", "type": "plucker"},
                                         {"name": "plucker_3", "type": "plucker",
                                          "size_px": OWN_SIZE}])
        env = json.loads(data.attrs["env_args"])
        env["azimuths_deg"] = [-45.0, 0.0, 45.0]
        data.attrs["env_args"] = json.dumps(env)
        for k in range(3):
            demo = data[f"demo_{k}"]
            demo.attrs["azimuth_offset_deg"] = [-45.0, 0.0, 45.0][k]
            steps = int(demo.attrs["num_samples"])
            for view in VIEWS:
                demo["obs"].create_dataset(f"{view}_reticle",
                                           data=np.zeros((steps, HEIGHT, WIDTH, 3), np.uint8),
                                           chunks=(1, HEIGHT, WIDTH, 3), compression="gzip")
                demo["obs"].create_dataset(f"{view}_plucker", data=plucker_frames(steps),
                                           chunks=(1, HEIGHT, WIDTH, 6), compression="gzip")
                demo["obs"].create_dataset(f"{view}_plucker_3",
                                           data=plucker_frames(steps, OWN_SIZE, OWN_SIZE),
                                           chunks=(1, OWN_SIZE, OWN_SIZE, 6), compression="gzip")
    return path


def test_listed_cues_are_checked_with_their_shapes_and_dtypes(with_cues):
    r = inspect_demos.inspect(with_cues)
    assert r["problems"] == []
    assert [c["name"] for c in r["cues"]] == ["axis_cue", "reticle", "plucker", "plucker_3"]
    assert r["cues"][3]["size_px"] == OWN_SIZE and "size_px" not in r["cues"][2]
    assert r["keys"]["obs/agentview_plucker"] == {"shape": f"(T,{HEIGHT},{WIDTH},6)",
                                                  "dtype": "float32"}
    assert r["keys"]["obs/eye_in_hand_plucker_3"] == {"shape": f"(T,{OWN_SIZE},{OWN_SIZE},6)",
                                                      "dtype": "float32"}
    assert r["azimuths"] == {"-45": 1, "0": 1, "45": 1}
    assert r["extra_obs"] == []


@pytest.mark.parametrize("spoil, expected", [
    (lambda f: f["data/demo_1/obs"].__delitem__("eye_in_hand_plucker"),
     "data/demo_1/obs/eye_in_hand_plucker: missing"),
    (lambda f: replace(f, "data/demo_0/obs/agentview_plucker",
                       plucker_frames(5).astype(np.float64), chunks=(1, HEIGHT, WIDTH, 6),
                       compression="gzip"),
     "data/demo_0/obs/agentview_plucker: dtype float64, expected float32"),
    (lambda f: replace(f, "data/demo_0/obs/agentview_plucker", 2 * plucker_frames(5),
                       chunks=(1, HEIGHT, WIDTH, 6), compression="gzip"),
     "data/demo_0/obs/agentview_plucker: ray directions are not unit vectors"),
    (lambda f: replace(f, "data/demo_0/obs/agentview_reticle",
                       np.zeros((5, HEIGHT + 1, WIDTH, 3), np.uint8),
                       chunks=(1, HEIGHT + 1, WIDTH, 3), compression="gzip"),
     "data/demo_0/obs: agentview_rgb is (4, 6) but agentview_reticle is (5, 6)"),
    # a cue with its own resolution must have it, not the RGB's
    (lambda f: replace(f, "data/demo_1/obs/agentview_plucker_3", plucker_frames(7),
                       chunks=(1, HEIGHT, WIDTH, 6), compression="gzip"),
     f"data/demo_1/obs/agentview_plucker_3: ({HEIGHT}, {WIDTH}), but its size_px is {OWN_SIZE}"),
    (lambda f: f["data/demo_2"].attrs.__setitem__("azimuth_offset_deg", 10.0),
     "data/demo_2: azimuth_offset_deg 10.0 is not one of env_args' azimuths_deg"),
    (lambda f: f["data"].attrs.__setitem__("cues", "[{\"name\": 1}]"),
     "data: attribute cues is not a JSON list"),
])
def test_each_cue_problem_is_named(with_cues, spoil, expected):
    r = spoil_and_inspect(with_cues, spoil)
    assert not r["ok"]
    assert any(p.startswith(expected) for p in r["problems"]), r["problems"]


def test_required_cues_must_be_listed_and_present(with_cues):
    assert inspect_demos.inspect(with_cues, VIEWS, ("plucker",))["ok"]
    r = inspect_demos.inspect(with_cues, VIEWS, ("trace",))
    assert "data: cue 'trace' asked for but not in the cues attribute" in r["problems"]


def test_a_cue_is_checked_by_its_recorded_format_not_by_its_name_or_type(tmp_path):
    """A cue of a type this checker has never heard of, whose entry carries the format the
    harness recorded (float32, one channel): its arrays are checked by that format."""
    path = make_file(tmp_path / "format.hdf5")
    fmt = {"dtype": "float32", "channels": 1, "kind": "image"}
    with h5py.File(path, "r+") as f:
        data = f["data"]
        data.attrs["cues"] = json.dumps([{"name": "heat", "type": "made_up", "format": fmt}])
        for k in range(3):
            demo = data[f"demo_{k}"]
            steps = int(demo.attrs["num_samples"])
            for view in VIEWS:
                demo["obs"].create_dataset(f"{view}_heat",
                                           data=np.zeros((steps, HEIGHT, WIDTH, 1), np.float32),
                                           chunks=(1, HEIGHT, WIDTH, 1), compression="gzip")
    r = inspect_demos.inspect(path)
    assert r["ok"], r["problems"]
    assert r["cues"] == [{"name": "heat", "type": "made_up", "format": fmt}]
    r = spoil_and_inspect(path, lambda f: replace(
        f, "data/demo_2/obs/agentview_heat", np.zeros((3, HEIGHT, WIDTH, 1), np.uint8),
        chunks=(1, HEIGHT, WIDTH, 1), compression="gzip"))
    assert "data/demo_2/obs/agentview_heat: dtype uint8, expected float32" in r["problems"]
    r = spoil_and_inspect(path, lambda f: f["data"].attrs.__setitem__("cues", json.dumps(
        [{"name": "heat", "type": "made_up", "format": {"dtype": "int7"}}])))
    assert any(p.startswith("data: attribute cues is not a JSON list") and "int7" in p
               for p in r["problems"]), r["problems"]
