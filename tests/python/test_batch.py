#!/usr/bin/python3
"""Batched queries (issue 22): `axisbench eval --batch K` against the reference server's
`--max-batch`. An episode's record does not depend on K, the worker count or the shard; a bad
entry of a batched reply fails its episode alone; a stall fails its request's episodes; a
server that does not take batches is refused before anything starts."""

import json
import pathlib

import pytest
from conftest import (BINARY, ROOT, episode_outcomes, eval_run,  # noqa: E402
                      policy_server as server)

TASK = str(ROOT / "tasks/pick_up_bowl.json")
RUN_TIMEOUT_S = 300
# Twelve bowl positions in the oracle's reach, one camera angle: every episode succeeds.
SWEEP = {"name": "batch_test",
         "grid": {"object": "bowl", "center": [0.5, 0.0], "extent": [0.3, 0.4], "nx": 3, "ny": 4},
         "max_steps": 60, "replan_steps": 1, "observation": {"privileged": True}}
ORACLE = ("--policy", "oracle", "--target", "bowl")

pytestmark = pytest.mark.skipif(not pathlib.Path(BINARY).exists(), reason="axisbench is not built")


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "sweep.json"
    path.write_text(json.dumps(SWEEP))
    return str(path)


def run_eval(sweep, out, url, *extra):
    return eval_run(TASK, sweep, out, url, *extra, timeout=RUN_TIMEOUT_S)


def test_outcomes_do_not_depend_on_batch_workers_or_shard(tmp_path, sweep):
    runs = {}
    with server(*ORACLE, "--max-batch", "16") as url:
        for k, workers in [("1", "1"), ("4", "2"), ("16", "1")]:
            out = tmp_path / f"k{k}_w{workers}"
            code, err = run_eval(sweep, out, url, "--batch", k, "--workers", workers)
            assert code == 0, err
            runs[(k, workers)] = episode_outcomes(out)
        sharded = {}
        for shard in ("0/2", "1/2"):
            out = tmp_path / f"shard{shard[0]}"
            code, err = run_eval(sweep, out, url, "--batch", "4", "--shard", shard)
            assert code == 0, err
            sharded.update(episode_outcomes(out))
        runs[("4", "shards")] = sharded
    reference = runs[("1", "1")]
    assert len(reference) == 12
    assert all(success and error is None for success, _, _, error in reference.values()), reference
    assert len({h for _, _, h, _ in reference.values()}) == 12  # the hash tells episodes apart
    for key, recs in runs.items():
        assert recs == reference, key
    config = json.loads((tmp_path / "k4_w2" / "config.json").read_text())
    assert config["batch"] == 4


def test_a_server_without_max_batch_is_refused_before_anything_starts(tmp_path, sweep):
    out = tmp_path / "run"
    with server("--policy", "zero") as url:
        code, err = run_eval(sweep, out, url, "--batch", "4")
    assert code == 2, err
    assert err[-1] == (f"axisbench: error: --batch 4: the policy server at {url} does not "
                       "advertise \"max_batch\" in its metadata, so it answers one observation per "
                       "request; use --batch 1"), err
    assert not out.exists()
    with server("--policy", "zero", "--max-batch", "2") as url:
        code, err = run_eval(sweep, out, url, "--batch", "4")
    assert code == 2, err
    assert err[-1].endswith("takes at most 2 observations per request (max_batch)"), err
    assert not out.exists()


# Each fault hits the first request the server receives: one worker, its first group's full
# batch of K = 4. Which episodes those are is not asserted, only how many fail and why.
@pytest.mark.parametrize("fault,errors,message", [
    ("batch-short", 4, "policy reply: \"batch\" has 3 replies for 4 observations"),
    ("entry-nan", 1, "policy reply: NaN in actions[0][0]"),
    ("entry-missing", 1, "policy reply: batch[1]: no \"actions\" in the reply"),
    ("hang", 4, "no reply within 2 s"),
])
def test_a_bad_batched_reply_fails_exactly_its_episodes(tmp_path, sweep, fault, errors, message):
    out = tmp_path / "run"
    with server(*ORACLE, "--max-batch", "4", "--fault", fault, "--fault-count", "1",
                "--fault-entry", "1") as url:
        code, err = run_eval(sweep, out, url, "--batch", "4", "--request-timeout", "2")
        assert code == 0, err  # one failed request is not three in a row: the worker goes on
        recs = episode_outcomes(out)
        assert len(recs) == 12
        failed = {i: r[3] for i, r in recs.items() if r[3] is not None}
        assert len(failed) == errors, failed
        assert all(message in e for e in failed.values()), failed
        assert all(r[0] for i, r in recs.items() if i not in failed), recs
        # The rerun finishes them, and they end as they would have.
        code, err = run_eval(sweep, out, url, "--batch", "4")
        assert code == 0, err
    rerun = episode_outcomes(out)
    assert all(rerun[i][0] and rerun[i][3] is None for i in failed), rerun



def fault_log_episodes(path):
    """The episodes the server's injected faults hit (its --fault-log), in order."""
    return [e for line in path.read_text().splitlines() if line
            for e in json.loads(line)["episodes"]]


# Every second request from the first gets a NaN (batched: in its first entry), six requests in
# all. Each is one episode's error and no more: a healthy reply comes between any two of them.
# (The rule before counted each such request towards the worker's limit and reset the count only
# when a clean episode ended, so the third stopped the worker, and every rerun stopped again.)
@pytest.mark.parametrize("batch,fault", [("8", "entry-nan"), ("1", "nan")])
def test_a_bad_entry_in_every_other_request_fails_its_episode_alone(tmp_path, sweep, batch, fault):
    out, log = tmp_path / "run", tmp_path / "faults.jsonl"
    with server(*ORACLE, "--max-batch", "8", "--fault", fault, "--fault-entry", "0",
                "--fault-every", "2", "--fault-count", "6", "--fault-log", str(log)) as url:
        code, err = run_eval(sweep, out, url, "--batch", batch)
    assert code == 0, err  # the whole sweep, in one go
    recs = episode_outcomes(out)
    assert len(recs) == 12
    poisoned = fault_log_episodes(log)
    assert len(poisoned) == 6 and len(set(poisoned)) == 6, poisoned
    failed = {i for i, r in recs.items() if r[3] is not None}
    assert failed == set(poisoned), (failed, poisoned)
    assert all("NaN in actions[0][0]" in recs[i][3] for i in failed), recs
    assert all(r[0] for i, r in recs.items() if i not in failed), recs


# A server that fails every entry of every request (each entry's actions NaN, or a reply of the
# wrong length, which fails the whole request) stops the worker at its third request: groups of
# two, so six episodes are recorded, all errors.
@pytest.mark.parametrize("fault,message", [
    ("nan", "NaN in actions[0][0]"),
    ("batch-short", "policy reply: \"batch\" has 1 replies for 2 observations"),
])
def test_a_server_that_fails_every_entry_stops_the_worker(tmp_path, sweep, fault, message):
    out = tmp_path / "run"
    with server(*ORACLE, "--max-batch", "2", "--fault", fault) as url:
        code, err = run_eval(sweep, out, url, "--batch", "2")
    assert code == 1, err
    assert err[-1].startswith("axisbench: error: eval stopped early: worker 0: 3 policy requests "
                              "in a row failed for every episode they held (last: "), err
    assert message in err[-1] and "rerun with the same --out" in err[-1], err
    recs = episode_outcomes(out)
    assert len(recs) == 6 and all(r[3] is not None for r in recs.values()), recs
