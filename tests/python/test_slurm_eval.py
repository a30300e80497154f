#!/usr/bin/python3
"""scripts/slurm/eval_array.sbatch run as two array tasks (Slurm's variables set by hand),
then merged with `axisbench report`: every episode of the sweep exactly once."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(os.environ.get("AXISBENCH_ROOT", pathlib.Path(__file__).resolve().parents[2]))
BINARY = os.environ.get("AXISBENCH_BINARY", str(ROOT / "build/src/app/axisbench"))


@pytest.mark.skipif(not pathlib.Path(BINARY).exists(), reason="axisbench is not built")
def test_array_shards_merge_to_the_whole_sweep(tmp_path):
    env = dict(os.environ, TASK=str(ROOT / "tasks/pick_up_bowl.json"),
               SWEEP=str(ROOT / "tasks/sweeps/pick_up_bowl_4x4.json"), OUT=str(tmp_path),
               AXISBENCH=BINARY, SERVER_ARGS="--policy zero", SLURM_ARRAY_TASK_COUNT="2")
    for index in ("0", "1"):
        env["SLURM_ARRAY_TASK_ID"] = index
        subprocess.run(["bash", str(ROOT / "scripts/slurm/eval_array.sbatch")], env=env,
                       check=True, timeout=300)
    subprocess.run([BINARY, "report", str(tmp_path / "shard_0"), str(tmp_path / "shard_1"),
                    "--out", str(tmp_path / "merged")], check=True, timeout=120)
    lines = (tmp_path / "merged" / "episodes.jsonl").read_text().splitlines()
    indices = sorted(json.loads(line)["index"] for line in lines)
    assert indices == list(range(16))
    report = json.loads((tmp_path / "merged" / "report.json").read_text())
    assert report["overall"]["episodes"] == 16
    assert report["overall"]["successes"] == 0  # the zero policy
    assert (tmp_path / "merged" / "heatmap_+0.png").stat().st_size > 1000
