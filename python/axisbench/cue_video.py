"""The cue on a real robot's video (scripts/cue_on_video.py): each frame of a camera video is
matched by timestamp to the nearest sample of a CSV of joint positions, the TCP pose computed
from them with the UR5e model (axisbench.robot.tcp_pose), the cue drawn for the camera's
calibration (axisbench.cue.render) and written beside the frame with the cue laid over it. A
frame with no joint sample within --tolerance-ms is skipped and counted.

Inputs:
  --video     any video OpenCV reads; frame k is at --video-start-s + k / fps seconds (the
              joint CSV's clock)
  --joints    CSV with a header: a time column (--time-column, seconds), six joint columns
              (--joint-columns, rad, base to wrist 3) and optionally a gripper opening column
              (--gripper-column, 0 closed .. 1 open)
  --calibration  JSON: {"K": 3x3, "distortion": [k1, k2, p1, p2(, k3...)] (OpenCV's model),
              "T_cw": 4x4 (robot base -> camera, metres), "width", "height" (optional: the
              video's)}
Frames are undistorted with the calibration before the cue is drawn (the cue is a pinhole
model's); the output's left half is the cue, the right half the undistorted frame with the cue
over it. A summary is printed as one JSON line: frames read, written, skipped (no joint sample
within the tolerance)."""

import argparse
import csv
import json
import sys

import numpy as np

CUE_ALPHA = 1.0  # the cue's pixels replace the frame's where it draws


def read_joints(path, time_column, joint_columns, gripper_column):
    """(t (N,), q (N, 6), gripper (N,) or None) sorted by time."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no samples")
    for c in [time_column, *joint_columns] + ([gripper_column] if gripper_column else []):
        if c not in rows[0]:
            raise ValueError(f"{path}: no column {c!r} (it has {', '.join(rows[0])})")
    t = np.array([float(r[time_column]) for r in rows])
    q = np.array([[float(r[c]) for c in joint_columns] for r in rows])
    g = np.array([float(r[gripper_column]) for r in rows]) if gripper_column else None
    order = np.argsort(t, kind="stable")
    return t[order], q[order], None if g is None else g[order]


def read_calibration(path):
    c = json.loads(open(path).read())
    for key in ("K", "T_cw"):
        if key not in c:
            raise ValueError(f"{path}: no {key!r}")
    K = np.asarray(c["K"], dtype=np.float64)
    T_cw = np.asarray(c["T_cw"], dtype=np.float64)
    if K.shape != (3, 3) or T_cw.shape != (4, 4):
        raise ValueError(f"{path}: K must be 3x3 and T_cw 4x4")
    dist = np.asarray(c.get("distortion", []), dtype=np.float64)
    return K, dist, T_cw


def nearest(t, when):
    """Index of the sample of sorted times `t` nearest to `when`."""
    i = int(np.searchsorted(t, when))
    if i == 0:
        return 0
    if i == len(t):
        return len(t) - 1
    return i if t[i] - when < when - t[i - 1] else i - 1


def overlay(frame_rgb, cue_rgb):
    """The frame with the cue's drawn (non-black) pixels over it."""
    drawn = cue_rgb.any(axis=2, keepdims=True)
    blend = (CUE_ALPHA * cue_rgb + (1 - CUE_ALPHA) * frame_rgb).astype(np.uint8)
    return np.where(drawn, blend, frame_rgb)


def run(video, joints, calibration, out, cue="axis_cue", tolerance_ms=50.0, video_start_s=0.0,
        time_column="t", joint_columns=tuple(f"q{i}" for i in range(6)), gripper_column=None):
    """Writes `out` and returns {"frames", "written", "skipped"}."""
    import cv2
    from axisbench import cue as cues
    from axisbench import robot

    t, q, g = read_joints(joints, time_column, list(joint_columns), gripper_column)
    K, dist, T_cw = read_calibration(calibration)
    cap = cv2.VideoCapture(str(video))
    if not cap.isOpened():
        raise ValueError(f"{video}: OpenCV cannot read it")
    fps = cap.get(cv2.CAP_PROP_FPS) or 30.0
    writer = None
    counts = {"frames": 0, "written": 0, "skipped": 0}
    try:
        while True:
            ok, bgr = cap.read()
            if not ok:
                break
            k = counts["frames"]
            counts["frames"] += 1
            when = video_start_s + k / fps
            i = nearest(t, when)
            if abs(t[i] - when) * 1e3 > tolerance_ms:
                counts["skipped"] += 1
                continue
            h, w = bgr.shape[:2]
            if dist.size:
                bgr = cv2.undistort(bgr, K, dist)
            frame = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
            image = cues.render(cue, K, T_cw, robot.tcp_pose(q[i]), w, h,
                                gripper=1.0 if g is None else float(np.clip(g[i], 0, 1)),
                                rgb=frame)
            if image.dtype != np.uint8:
                raise ValueError(f"cue {cue!r} is not an image cue")
            tile = np.concatenate([image, overlay(frame, image)], axis=1)
            if writer is None:
                writer = cv2.VideoWriter(str(out), cv2.VideoWriter_fourcc(*"mp4v"), fps,
                                         (2 * w, h))
                if not writer.isOpened():
                    raise ValueError(f"{out}: OpenCV cannot write it")
            writer.write(cv2.cvtColor(tile, cv2.COLOR_RGB2BGR))
            counts["written"] += 1
    finally:
        cap.release()
        if writer is not None:
            writer.release()
    return counts


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--video", required=True)
    p.add_argument("--joints", required=True, help="CSV of timestamped joint positions")
    p.add_argument("--calibration", required=True, help="JSON with K, distortion, T_cw")
    p.add_argument("--out", required=True, help="output video (MP4): cue | overlay")
    p.add_argument("--cue", default="axis_cue", help="a preset (axis_cue, reticle, ...)")
    p.add_argument("--tolerance-ms", type=float, default=50.0,
                   help="largest gap between a frame and its joint sample")
    p.add_argument("--video-start-s", type=float, default=0.0,
                   help="the first frame's time on the CSV's clock")
    p.add_argument("--time-column", default="t")
    p.add_argument("--joint-columns", default="q0,q1,q2,q3,q4,q5")
    p.add_argument("--gripper-column", default=None)
    a = p.parse_args(argv)
    try:
        counts = run(a.video, a.joints, a.calibration, a.out, cue=a.cue,
                     tolerance_ms=a.tolerance_ms, video_start_s=a.video_start_s,
                     time_column=a.time_column, joint_columns=a.joint_columns.split(","),
                     gripper_column=a.gripper_column)
    except (ValueError, OSError) as e:
        print(f"cue_on_video: error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(counts))
    return 0
