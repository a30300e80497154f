"""The cues for any camera, the simulator's or a real robot's: axisbench.cue.render draws a cue
of any type in the cue table (the C++ cue layer, the observer's own code) from a camera's K and
T_cw (world = robot base frame -> camera, OpenCV convention) and the TCP pose in the base frame
(axisbench.robot.tcp_pose(q) from joint positions).

    img = axisbench.cue.render("axis_cue", K, T_cw, axisbench.robot.tcp_pose(q), 640, 480)

Image cues come back as H x W x 3 uint8 RGB, float cues (plucker) as float32 H x W x 6.
`depth` (metres along the optical axis, H x W) is needed by reticle; `rgb` (H x W x 3 uint8)
by the overlay cues; `history` (N x 3 TCP positions, oldest first, the current last) by trace
(default: the current position only)."""

import json

import numpy as np

from axisbench import native


def names():
    """The built-in presets (cue_spec.hpp): axis_cue, axis_overlay, ..., plucker_64."""
    return list(native.load().cue_names())


def describe(cue):
    """The cue's full configuration and its format (dtype, channels), as the HDF5 `cues`
    attribute records it."""
    return native.load().cue_format(json.dumps(cue))


def render(cue, K, T_cw, tcp_pose, width, height, gripper=1.0, depth=None, rgb=None,
           history=None):
    """The cue `cue` (a preset name or a cue object, as a task's cue list holds it) of a camera
    with intrinsics K (3x3) and extrinsics T_cw (4x4, world -> camera) for the TCP pose
    tcp_pose (4x4, base frame), at width x height. gripper: 0 closed .. 1 fully open. Raises
    ValueError naming a bad argument or a missing input the cue needs."""
    if isinstance(cue, str) and cue not in names():
        raise ValueError(f"cue: unknown cue {cue!r}; the presets are {', '.join(names())} "
                         f"(or give a cue object with a 'type')")
    return native.load().render_cue(
        json.dumps(cue), np.asarray(K, dtype=np.float64), np.asarray(T_cw, dtype=np.float64),
        np.asarray(tcp_pose, dtype=np.float64), int(width), int(height), float(gripper),
        depth=depth, rgb=rgb,
        history=None if history is None else np.asarray(history, dtype=np.float64))
