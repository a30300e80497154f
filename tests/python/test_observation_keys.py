#!/usr/bin/python3
"""A server's "observation_keys" (issue 34, item 1): a policy that says which keys it reads gets
those alone, and every episode ends as it does when the policy gets everything; a key the run
cannot send is refused before any worker starts. The harness's side of what it then skips
(renders, cues) is tests/rollout/observer_test.cpp's."""

import json
import pathlib

import cv2
import pytest
from conftest import (BINARY, ROOT, episode_outcomes, eval_run,  # noqa: E402
                      policy_server as server)

TASK = str(ROOT / "tasks/pick_up_bowl.json")
RUN_TIMEOUT_S = 300
# Four bowl positions in the oracle's reach: it reads the bowl's position and the TCP's.
SWEEP = {"name": "keys_test",
         "grid": {"object": "bowl", "center": [0.5, 0.0], "extent": [0.2, 0.3], "nx": 2, "ny": 2},
         "max_steps": 60, "replan_steps": 1, "observation": {"privileged": True}}
ORACLE = ("--policy", "oracle", "--target", "bowl")
TWO_KEYS = ["observation/state", "privileged/bowl_pos"]

pytestmark = pytest.mark.skipif(not pathlib.Path(BINARY).exists(), reason="axisbench is not built")


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "sweep.json"
    path.write_text(json.dumps(SWEEP))
    return str(path)


def run_eval(sweep, out, url, *extra):
    return eval_run(TASK, sweep, out, url, *extra, timeout=RUN_TIMEOUT_S)


@pytest.mark.parametrize("batch", ["1", "4"])
def test_a_server_that_reads_two_keys_receives_those_alone_and_the_same_outcomes(
        tmp_path, sweep, batch):
    runs, received = {}, {}
    for name, advertised in [("all", []), ("two", ["--observation-keys", ",".join(TWO_KEYS)])]:
        keys_file = tmp_path / f"{name}_keys.json"
        with server(*ORACLE, "--max-batch", "4", "--record-keys", keys_file, *advertised) as url:
            code, err = run_eval(sweep, tmp_path / name, url, "--batch", batch)
        assert code == 0, err
        runs[name] = episode_outcomes(tmp_path / name)
        received[name] = set(json.loads(keys_file.read_text()))
    assert received["two"] == set(TWO_KEYS), received["two"]
    assert received["all"] > set(TWO_KEYS) and "observation/image" in received["all"]
    assert len(runs["all"]) == 4 and all(s and e is None for s, _, _, e in runs["all"].values())
    assert runs["two"] == runs["all"]
    metadata = json.loads((tmp_path / "two" / "policy_metadata.json").read_text())
    assert metadata["observation_keys"] == TWO_KEYS


@pytest.mark.parametrize("keys,needle", [
    ("observation/state,observation/image_depth",
     "reads \"observation/image_depth\" (its metadata's observation_keys), which this run does "
     "not send; it sends: observation/image, "),
    ("observation/state,privileged/cup_pos", "reads \"privileged/cup_pos\""),
])
def test_a_key_the_run_cannot_send_is_refused_before_any_worker_starts(tmp_path, sweep, keys,
                                                                       needle):
    out = tmp_path / "run"
    with server(*ORACLE, "--observation-keys", keys) as url:
        code, err = run_eval(sweep, out, url)
    assert code == 2, err
    assert len(err) == 1, err  # one line, and no worker's
    assert err[0].startswith(f"axisbench: error: the policy server at {url} "), err
    assert needle in err[0], err
    assert not out.exists()


def test_privileged_keys_without_privileged_say_how_to_send_them(tmp_path):
    sweep = tmp_path / "plain.json"
    sweep.write_text(json.dumps({**SWEEP, "observation": {}}))
    out = tmp_path / "run"
    with server(*ORACLE, "--observation-keys", ",".join(TWO_KEYS)) as url:
        code, err = run_eval(str(sweep), out, url)
    assert code == 2 and len(err) == 1, err
    assert "reads \"privileged/bowl_pos\"" in err[0], err
    assert "(eval --privileged sends privileged/* keys)" in err[0], err
    assert not out.exists()


def test_a_video_shows_the_views_a_policy_of_two_keys_does_not_read(tmp_path, sweep):
    out = tmp_path / "run"
    with server(*ORACLE, "--observation-keys", ",".join(TWO_KEYS)) as url:
        code, err = run_eval(sweep, out, url, "--limit", "1", "--video", "all")
    assert code == 0, err
    video = cv2.VideoCapture(str(out / "videos" / "episode_0.mp4"))
    ok, frame = video.read()
    assert ok and frame.shape[1] == 4 * 256, frame.shape  # front | wrist | their cues
