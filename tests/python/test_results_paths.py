"""Committed results travel: nothing under results/ names an absolute path of the machine it
ran on (a checkpoint under /work/..., a suite file under /tmp/...). Paths are relative to the
repository, checkpoints are named by their cache key. System paths that are the same on every
Debian machine (/usr/..., /dev/...) are allowed."""

import re
import subprocess

from conftest import ROOT

# An absolute path: a slash after a delimiter, then at least two path segments.
ABSOLUTE = re.compile(r"""(?:^|(?<=[\s"'(\[=,;<>`]))(/[A-Za-z0-9_.+-]+(?:/[A-Za-z0-9_.+-]*)+)""")
# Embedded images (base64 holds slashes of its own) and URLs are not paths.
NOT_PATHS = re.compile(r"""data:[^"')\s]*|[a-z][a-z0-9+.-]*://[^\s"')<>]*""")
SYSTEM = ("/usr/", "/dev/", "/proc/", "/bin/", "/etc/")
TEXT_SUFFIXES = {".json", ".jsonl", ".md", ".html", ".txt", ".csv", ".sh", ".log", ".svg"}


def absolute_paths(text):
    """The machine paths in `text` (system paths excluded)."""
    text = NOT_PATHS.sub(" ", text)
    return [p for p in ABSOLUTE.findall(text) if not p.startswith(SYSTEM)]


def committed_results():
    out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z", "results"],
                         capture_output=True, check=True).stdout.decode()
    files = [ROOT / f for f in out.split("\0") if f]
    assert files, "git lists no committed file under results/"
    return [f for f in files if f.suffix in TEXT_SUFFIXES and f.is_file()]


def test_the_pattern_finds_machine_paths_and_spares_the_rest():
    assert absolute_paths('"checkpoint": "/work/main/results/.cache/models/ab12/model.pt"') == [
        "/work/main/results/.cache/models/ab12/model.pt"]
    assert absolute_paths("suite `/tmp/x/suites/axisbench_v1.json`") == [
        "/tmp/x/suites/axisbench_v1.json"]
    assert absolute_paths("run <code>/root/runs/a</code>") == ["/root/runs/a"]
    assert absolute_paths('"checkpoint": "models/ab12/model.pt", "suite": "suites/v1.json"') == []
    assert absolute_paths("/usr/bin/python3 scripts/serve_policy.py --policy ws://127.0.0.1:8000/x") == []
    assert absolute_paths('<img src="data:image/jpeg;base64,/9j/4AAQSkZJRg/abc">') == []
    assert absolute_paths("a ratio 1/2/3 and results/a/b") == []


def test_no_committed_result_names_an_absolute_path():
    found = {}
    for f in committed_results():
        paths = absolute_paths(f.read_text(errors="replace"))
        if paths:
            found[str(f.relative_to(ROOT))] = sorted(set(paths))[:3]
    assert not found, "absolute machine paths in committed results:\n" + "\n".join(
        f"  {k}: {v}" for k, v in sorted(found.items()))
