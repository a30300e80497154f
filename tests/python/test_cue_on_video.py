#!/usr/bin/python3
"""The cue for a real robot (issue 33): scripts/cue_on_video.py on a short video the test makes
(OpenCV), a CSV of joint positions with a gap and a calibration JSON: every frame with a joint
sample within the tolerance is written (cue | overlay, side by side), the others are skipped and
counted; the written cue is axisbench.cue.render's for that frame's joints; bad input is one
line, exit 2. And axisbench.cue.render's own checks."""

import json
import subprocess

import numpy as np
import pytest
from conftest import PYTHON, SCRIPTS  # noqa: E402

from axisbench import paths

W, H = 96, 64          # pixels
FPS = 10.0
FRAMES = 12
GAP = range(5, 8)      # frames whose joint samples are missing from the CSV
TOLERANCE_MS = 30.0    # samples sit 10 ms off their frame's time, the gap's are 100 ms away
# mp4v at this size: a drawn arrow's pixels survive the codec within this many grey levels on
# average over the cue half
MEAN_ABS_LEVELS = 12.0
Q0 = np.array([2.84, -1.68, 1.97, -1.86, -1.57, 1.27])  # rad: the harness's start pose, about

native_built = any(paths.NATIVE_DIR.glob("_native*.so"))
pytestmark = pytest.mark.skipif(not native_built, reason="the Python module is not built")


def calibration():
    """A camera 1.2 m in front of the robot looking back at the workspace (OpenCV frame)."""
    from axisbench import cue  # noqa: F401 (the module must load)
    eye, target = np.array([1.3, 0.0, 0.6]), np.array([0.45, 0.0, 0.1])
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R_wc = np.stack([x, y, z], axis=1)
    T_cw = np.eye(4)
    T_cw[:3, :3] = R_wc.T
    T_cw[:3, 3] = -R_wc.T @ eye
    K = [[80.0, 0, (W - 1) / 2], [0, 80.0, (H - 1) / 2], [0, 0, 1]]
    return {"K": K, "distortion": [0.0, 0.0, 0.0, 0.0], "T_cw": T_cw.tolist()}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    import cv2
    d = tmp_path_factory.mktemp("video")
    video = d / "camera.mp4"
    w = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), FPS, (W, H))
    for k in range(FRAMES):
        w.write(np.full((H, W, 3), 40 + 10 * k, np.uint8))
    w.release()
    rows = ["t,q0,q1,q2,q3,q4,q5,gripper"]
    for k in range(FRAMES):
        if k in GAP:
            continue
        q = Q0 + 0.05 * k
        rows.append(",".join(map(str, [k / FPS + 0.01, *q, 1.0 - k / FRAMES])))
    (d / "joints.csv").write_text("\n".join(rows) + "\n")
    (d / "calib.json").write_text(json.dumps(calibration()))
    return d


def run(*args):
    return subprocess.run([PYTHON, SCRIPTS / "cue_on_video.py", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_frames_with_a_joint_sample_are_drawn_and_the_others_counted(inputs):
    import cv2
    from axisbench import cue, robot
    out = inputs / "out.mp4"
    p = run("--video", inputs / "camera.mp4", "--joints", inputs / "joints.csv",
            "--calibration", inputs / "calib.json", "--out", out, "--tolerance-ms", TOLERANCE_MS,
            "--gripper-column", "gripper")
    assert p.returncode == 0, p.stderr
    counts = json.loads(p.stdout)
    assert counts == {"frames": FRAMES, "written": FRAMES - len(GAP), "skipped": len(GAP)}
    cap = cv2.VideoCapture(str(out))
    frames = []
    while True:
        ok, bgr = cap.read()
        if not ok:
            break
        frames.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
    assert len(frames) == FRAMES - len(GAP) and frames[0].shape == (H, 2 * W, 3)
    c = calibration()
    kept = [k for k in range(FRAMES) if k not in GAP]
    for frame, k in zip(frames, kept):
        want = cue.render("axis_cue", c["K"], c["T_cw"], robot.tcp_pose(Q0 + 0.05 * k), W, H,
                          gripper=1.0 - k / FRAMES)
        assert want.any(), "the cue draws inside the image"
        diff = np.abs(frame[:, :W].astype(int) - want.astype(int)).mean()
        assert diff < MEAN_ABS_LEVELS, (k, diff)


def test_bad_input_is_one_line_and_exit_2(inputs):
    p = run("--video", inputs / "camera.mp4", "--joints", inputs / "joints.csv",
            "--calibration", inputs / "calib.json", "--out", inputs / "x.mp4",
            "--joint-columns", "a,b,c,d,e,f")
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert "no column 'a'" in p.stderr
    p = run("--video", inputs / "camera.mp4", "--joints", inputs / "joints.csv",
            "--calibration", inputs / "calib.json", "--out", inputs / "x.mp4", "--cue", "sparkles")
    assert p.returncode == 2 and "sparkles" in p.stderr, p.stderr


def test_render_refuses_bad_arguments_naming_them():
    from axisbench import cue, robot
    c = calibration()
    X = robot.tcp_pose(Q0)
    for kwargs, needle in [(dict(K=np.eye(2)), "K"), (dict(T_cw=np.ones((4, 4))), "T_cw"),
                           (dict(width=0), "width"), (dict(gripper=2.0), "gripper"),
                           (dict(cue="reticle"), "depth"), (dict(cue="nope"), "nope")]:
        args = dict(cue="axis_cue", K=c["K"], T_cw=c["T_cw"], tcp_pose=X, width=W, height=H)
        args.update(kwargs)
        with pytest.raises(ValueError, match=needle):
            cue.render(**args)
    img = cue.render({"name": "thin", "type": "axis", "thickness_px": 1}, c["K"], c["T_cw"], X, W, H)
    assert img.shape == (H, W, 3) and img.any()
    assert cue.render("plucker", c["K"], c["T_cw"], X, W, H).shape == (H, W, 6)
