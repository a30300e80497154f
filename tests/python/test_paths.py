"""axisbench.paths: the checkout's root, and portable(), how a file is named in what travels
(server metadata, study summaries): never by this machine's absolute path."""

import json
import os

from axisbench import paths
from conftest import ROOT


def test_a_file_in_the_checkout_is_named_relative_to_it():
    assert paths.portable(ROOT / "tasks" / "pick_up_bowl.json") == "tasks/pick_up_bowl.json"
    assert paths.portable(ROOT / "results" / "tmp" / "x" / "model.pt") == "results/tmp/x/model.pt"


def test_a_relative_path_is_the_working_directorys(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT / "tasks")
    assert paths.portable("pick_up_bowl.json") == "tasks/pick_up_bowl.json"
    assert paths.portable("../robots") == "robots"


def test_a_file_in_a_study_stage_is_named_by_its_kind_and_key_wherever_the_cache_is(tmp_path):
    for cache in (tmp_path / "cache", ROOT / "results" / "tmp" / f"portable_{os.getpid()}"):
        stage = cache / "models" / "0123456789abcdef0123"
        stage.mkdir(parents=True)
        try:
            (stage / paths.STAGE_RECORD).write_text(json.dumps({"kind": "models"}))
            assert paths.portable(stage / "model.pt") == "models/0123456789abcdef0123/model.pt"
            assert paths.portable(stage / "model_step100.pt") == \
                "models/0123456789abcdef0123/model_step100.pt"
            # without the runner's record, a folder is no stage
            (stage / paths.STAGE_RECORD).unlink()
            assert not paths.portable(stage / "model.pt").startswith("models/")
        finally:
            (stage / paths.STAGE_RECORD).unlink(missing_ok=True)
            for d in (stage, stage.parent, cache):
                d.rmdir()


def test_a_file_outside_the_checkout_and_any_cache_is_named_by_its_name_and_a_note(tmp_path):
    name = paths.portable(tmp_path / "elsewhere" / "policy.pt")
    assert name == f"policy.pt {paths.OUTSIDE_NOTE}"
    assert str(tmp_path) not in name and not name.startswith("/")
