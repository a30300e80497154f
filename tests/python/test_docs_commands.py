"""Every command of README.md and docs/*.md runs, so that none of them can go stale.

What is run: each fenced ```sh or ```bash block of README.md and docs/*.md, one logical line at
a time (a line ending in `\\` continues on the next; blank and comment lines are skipped, a
trailing `# comment` is bash's to ignore). Each block runs in order in its own working
directory, a fresh copy of the checkout (its tracked and not-ignored files), so a file one
command makes is there for the next and nothing is written into the checkout (but for the
fuzzer's build, kept in the checkout's build-fuzz/, where scripts/test.sh builds it); in that copy
`build/src/app/axisbench` is a link to $AXISBENCH_BINARY, and AXISBENCH_ROOT points at it.

How, command by command: every command must match one of RULES (the first that matches), or
test_every_command_matches_a_rule fails, naming the file and the line; nothing is skipped
silently. Where a page gives a command at its real size, SUBSTITUTIONS (an explicit table, each
row with its reason) makes it small before it runs; a row that no command uses any more fails
test_every_substitution_is_used. A command must exit 0, and where it names `--out PATH`, PATH
must exist afterwards.

Policy servers: a `scripts/serve_policy.py … --port N [&]` line is started by the test (on a
free port; the page's own port N is remembered) and stopped when its block ends; a later
`ws://localhost:N` or `ws://127.0.0.1:N` of that block is that server. Any other ws:// address
(`ws://HOST:PORT`, a cluster's `ws://gpu07:8000`) is the reference zero server, which the test
starts once (`--max-batch 8`, so `--batch 8` is accepted).

Not run: `scripts/quickstart.sh` and `scripts/test.sh`. CI runs scripts/test.sh itself, and it
is what runs this test; quickstart.sh rebuilds the tree and then runs the same commands the
README's blocks run (info, render, demo, inspect_demos, replay, eval, report). Studies run as
`--dry-run` (tests/python/test_experiments.py runs every study file with --quick); Slurm
submissions run against a stand-in `sbatch` that records its arguments and answers job ids, so
the scripts' own checks and path handling run (tests/python/test_slurm_cluster.py submits to a
real scheduler). The profiling recipe of docs/benchmarks.md runs its evaluation without valgrind
(callgrind takes minutes of CPU for it), so its last step, annotating callgrind's output, is
only syntax-checked with `bash -n`: the one command here that does not run.

Besides: links between these pages resolve (files and #anchors), no page names an issue number,
and results/README.md names no absolute machine path.
"""

import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
import time

import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import BINARY, ROOT, policy_server  # noqa: E402

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
COMMAND_TIMEOUT_S = 300  # one command, on a loaded 2-core machine

# (pattern, replacement, why). Applied in order to every command before it runs.
SUBSTITUTIONS = [
    (r"(demo --task tasks/pick_place_bowl\.json) --episodes 200\b", r"\1 --episodes 4",
     "200 demonstrations -> 4 (replay --demo 3 needs four)"),
    (r"(demo --task tasks/pick_up_bowl\.json) --episodes 200\b", r"\1 --episodes 2",
     "200 demonstrations -> 2"),
    (r"--episodes 100\b", "--episodes 2", "100 demonstrations -> 2"),
    (r"--epochs 10\b", "--epochs 1", "training: one epoch"),
    (r"--steps 8000\b", "--steps 2 --batch-size 16",
     "Diffusion Policy: 2 gradient steps of 16 samples"),
    (r"(build/src/app/axisbench eval )", r"\1--limit 2 ",
     "a sweep (16 or more episodes) -> its first 2 missing episodes"),
    (r"(build/src/app/axisbench suite run .*)$", r"\1 --shard 0/64 --axes nominal",
     "the suite's 368 episodes -> one shard of 64 of its nominal axis (3 episodes)"),
    (r"(bench physics --json)$", r"\1 --steps 20 --repeats 1", "physics: 20 steps, once"),
    (r"(bench render)( --cues \S+)?$", r"\1\2 --observations 4 --repeats 1",
     "render: 4 observations, once"),
    (r"(bench policy --json) --loop-episodes 64$",
     r"\1 --loop-episodes 2 --loop-steps 5 --repeats 1",
     "policy: 2 closed-loop episodes of 5 steps, once"),
    (r"(bench demo --task \S+)$", r"\1 --episodes 2", "demo throughput: 2 demonstrations"),
    (r"(bench batch --latency-ms 50) --episodes 64 --steps 30$",
     r"\1 --episodes 4 --steps 5 --batch 1,4 --workers 1",
     "batched queries: 4 episodes of 5 steps, K = 1 and 4, one worker"),
    (r"(bench stages)$", r"\1 --task tasks/pick_up_bowl.json --repeats 1",
     "stage checks: one task's one episode"),
    (r"(scripts/bench_python\.py)$", r"\1 --image-size 32 --steps 3 --envs 2 --episodes 1 "
     r"--episode-steps 2 --repeats 1", "the Python benchmark: a few steps and one short episode"),
    (r"(scripts/bench_train\.py --profile 10)$", r"\1 --steps 2 --warmup 1 --samples 64 "
     r"--batch-size 16", "the training profile: 2 timed steps of 16 samples"),
    (r"^scripts/fuzz\.sh$", "scripts/fuzz.sh 2000", "10^6 fuzz inputs -> 2000"),
    (r"(scripts/soak\.py) --episodes 1000 --workers 2 --steps 20$",
     r"\1 --episodes 300 --workers 2 --steps 5 --warmup-frac 0.3 --max-growth-pct 100",
     "the soak's 1000 episodes of 20 steps -> 300 of 5, enough for a memory sample in each "
     "window it compares (sampled every 0.5 s; warm-up the first 30 %, since in a run this "
     "short a worker may not be up after the first 10 %); every episode must still be recorded "
     "once without an error, but a run of seconds cannot measure growth (the server's memory moved "
     "8 % in one 7 s trial), so the growth limit is lifted"),
    (r"/shared/runs/", "runs/", "a cluster's shared filesystem -> the block's directory"),
    (r"valgrind --tool=callgrind --callgrind-out-file=\S+ ", "",
     "the profiling run without valgrind (the shim still preloaded): under callgrind one episode "
     "of one worker took 38 s of CPU (73 s wall) on the loaded 2-core machine, and this block "
     "(2 episodes, 2 workers) over 4 minutes, past CI's budget"),
]

_SERVER = r"^(/usr/bin/python3 )?scripts/serve_policy\.py (?!.*--help)(?P<args>.*?)(\s*&)?$"
_AXISBENCH = (r"^(LP_NUM_THREADS=1 )?build/src/app/axisbench "
              r"(info|render|demo|replay|cues|eval|report|page|leaderboard|"
              r"suite (run|score|compare)|bench (physics|render|policy|batch|demo|stages))( |$)")

# (name, pattern, what the test does). The first rule whose pattern matches a command applies.
RULES = [
    ("exempt", r"^scripts/(quickstart|test)\.sh$",
     "not run: CI runs scripts/test.sh (which runs this test); see the module docstring"),
    ("server", _SERVER, "started by the test on a free port until the block ends"),
    ("study", r"^scripts/experiments/run\.py experiments/\w+\.json( --quick)?( --tasks \S+)?$",
     "run with --dry-run: the stages are listed and the study file checked"),
    ("study", r"^scripts/experiments/novel_position\.sh$", "run with --dry-run"),
    ("slurm", r"^scripts/slurm/submit_(eval|suite)\.sh \d+ \S+ ",
     "run against a stand-in sbatch"),
    ("axisbench", _AXISBENCH, "run"),
    ("tool", r"^(/usr/bin/python3 )?scripts/(inspect_demos|train_bc|cue_gallery|soak|bench_train|bench_python)\.py( |$)",
     "run"),
    ("fuzz", r"^scripts/fuzz\.sh( |$)",
     "run (the fuzzer built once, in the checkout's build-fuzz/)"),
    # The profiling recipe of docs/benchmarks.md.
    ("shell", r"^mkdir -p [\w/]+$", "run"),
    ("shell", r"^printf '[^']*' > prof/\S+$", "run"),
    ("shell", r"^g\+\+ -shared -fPIC -O2 prof/\S+ -o prof/\S+$", "run"),
    ("shell", r"^LD_PRELOAD=\S+ LP_NUM_THREADS=1 valgrind --tool=callgrind \S+ "
              r"build/src/app/axisbench eval ", "run"),
    ("syntax", r"^for f in prof/cg\.\*; do callgrind_annotate .*; done$",
     "bash -n only: the profiling run above runs without valgrind (see SUBSTITUTIONS), so there "
     "is no callgrind output to annotate"),
]


class Command:
    def __init__(self, page, line, text):
        self.page, self.line, self.text = page, line, text
        # bash ignores a trailing comment; the rules see the command without it.
        self.bare = re.sub(r"\s+#(\s.*)?$", "", text).strip()

    @property
    def where(self):
        return f"{self.page.relative_to(ROOT)}:{self.line}"

    def rule(self):
        for name, pattern, _ in RULES:
            if re.search(pattern, self.bare):
                return name
        return None

    def substituted(self):
        text = self.bare
        for pattern, replacement, _ in SUBSTITUTIONS:
            text = re.sub(pattern, replacement, text)
        return text


def blocks_of(page):
    """[(first line, [Command, ...])] of the page's ```sh and ```bash blocks."""
    blocks, lines = [], page.read_text().splitlines()
    i = 0
    while i < len(lines):
        if re.match(r"^```(sh|bash)\s*$", lines[i]):
            start, commands, pending, pending_line = i + 1, [], "", None
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                line = lines[i]
                if pending_line is None:
                    pending_line = i + 1
                if line.endswith("\\"):
                    pending += line[:-1] + " "
                else:
                    pending += line
                    text = re.sub(r"\s+", " ", pending).strip()
                    if text and not text.startswith("#"):
                        commands.append(Command(page, pending_line, text))
                    pending, pending_line = "", None
                i += 1
            blocks.append((start, commands))
        i += 1
    return blocks


BLOCKS = [(page, line, commands) for page in PAGES for line, commands in blocks_of(page)]
COMMANDS = [c for _, _, commands in BLOCKS for c in commands]


def test_the_pages_have_commands():
    assert (ROOT / "docs").is_dir() and len(PAGES) > 1
    assert len(COMMANDS) > 20, [c.where for c in COMMANDS]


def test_every_command_matches_a_rule():
    unmatched = [f"{c.where}: {c.text}" for c in COMMANDS if c.rule() is None]
    assert not unmatched, ("commands no rule of test_docs_commands.py runs (add a rule, or "
                           "write the command so that one does):\n" + "\n".join(unmatched))


def test_every_substitution_is_used():
    unused = [why for pattern, _, why in SUBSTITUTIONS
              if not any(re.search(pattern, c.bare) for c in COMMANDS)]
    assert not unused, f"substitutions no command uses any more: {unused}"


# --- running a block -------------------------------------------------------------------------

def checkout_files():
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z", "--cached", "--others",
                              "--exclude-standard"], capture_output=True, check=True).stdout
        return [p for p in out.decode().split("\0") if p and (ROOT / p).is_file()]
    except (OSError, subprocess.CalledProcessError):
        skip = re.compile(r"^(\.git|build[^/]*|results/(\.cache|tmp|quickstart))(/|$)|\.hdf5$")
        return [str(p.relative_to(ROOT)) for p in ROOT.rglob("*")
                if p.is_file() and not skip.search(str(p.relative_to(ROOT)))]


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    """One copy of the checkout's files (modification times kept), copied again per block."""
    base = tmp_path_factory.mktemp("checkout")
    files = checkout_files()
    for rel in files:
        (base / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / rel, base / rel)
    # Folders keep their times too: scripts/fuzz.sh rebuilds when anything is newer than its binary.
    for folder in sorted({p for rel in files for p in pathlib.Path(rel).parents}, reverse=True):
        shutil.copystat(ROOT / folder, base / folder)
    binary = base / "build/src/app/axisbench"
    binary.parent.mkdir(parents=True, exist_ok=True)
    binary.symlink_to(pathlib.Path(BINARY).resolve())
    return base


@pytest.fixture(scope="module")
def zero_server():
    """The reference zero server for ws:// addresses no block starts itself (started once)."""
    servers = []
    def url():
        if not servers:
            cm = policy_server("--policy", "zero", "--max-batch", "8")
            servers.append((cm, cm.__enter__()))
        return servers[0][1]
    yield url
    for cm, _ in servers:
        cm.__exit__(None, None, None)


def stub_sbatch(directory):
    """A stand-in sbatch: appends its arguments to $STUB_SBATCH_LOG, prints a job id."""
    directory.mkdir(exist_ok=True)
    sbatch = directory / "sbatch"
    sbatch.write_text('#!/bin/sh\necho "$@" >> "$STUB_SBATCH_LOG"\n'
                      'echo $((1000 + $(wc -l < "$STUB_SBATCH_LOG")))\n')
    sbatch.chmod(0o755)
    return directory


def out_path(text):
    words = shlex.split(text, comments=True)
    return next((words[i + 1] for i, w in enumerate(words[:-1]) if w == "--out"), None)


def run_block(commands, workdir, zero_server):
    env = {**os.environ, "AXISBENCH_ROOT": str(workdir), "AXISBENCH_BINARY": str(BINARY),
           "PWD": str(workdir), "FUZZ_BUILD_DIR": str(ROOT / "build-fuzz")}
    servers, urls = [], {}
    try:
        for c in commands:
            rule, text = c.rule(), c.substituted()
            assert rule, f"{c.where}: no rule runs this command: {c.text}"
            if rule == "exempt":
                continue
            if rule == "server":
                args = shlex.split(re.search(_SERVER, text)["args"])
                port = None
                if "--port" in args:
                    k = args.index("--port")
                    port = args[k + 1]
                    del args[k:k + 2]
                # A file the block made (a checkpoint) is named from where the server runs.
                args = [str(workdir / a) if (workdir / a).is_file() else a for a in args]
                cm = policy_server(*args)
                url = cm.__enter__()
                servers.append(cm)
                if port:
                    urls[port] = url
                continue
            def address(m):
                if m["host"] in ("localhost", "127.0.0.1") and m["port"] in urls:
                    return urls[m["port"]]
                return zero_server()
            text = re.sub(r"ws://(?P<host>[\w.-]+):(?P<port>\w+)", address, text)
            run_env = env
            if rule == "study":
                text += " --dry-run"
            if rule == "syntax":
                text = f"bash -n -c {shlex.quote(text)}"
            if rule == "slurm":
                log = workdir / "sbatch.log"
                run_env = {**env, "STUB_SBATCH_LOG": str(log),
                           "PATH": f"{stub_sbatch(workdir / 'stub-bin')}:{env['PATH']}"}
            started = time.monotonic()
            proc = subprocess.run(["bash", "-c", text], cwd=workdir, env=run_env,
                                  capture_output=True, text=True, timeout=COMMAND_TIMEOUT_S)
            print(f"{c.where}: {time.monotonic() - started:.1f} s: {text}")  # shown by pytest -s
            output = (proc.stdout + proc.stderr)[-3000:]
            assert proc.returncode == 0, (f"{c.where}: exit {proc.returncode}\n  as documented: "
                                          f"{c.text}\n  as run: {text}\n{output}")
            if rule == "slurm":  # a job array and the job that merges (or scores) it
                assert proc.stdout.strip().splitlines()[-1].startswith("submitted array"), output
                submitted = log.read_text().splitlines()
                assert len(submitted) >= 2 and "--array=0-" in submitted[-2], submitted
                assert "--dependency=afterok:" in submitted[-1], submitted
            out = out_path(text)
            if out:
                assert (workdir / out).exists(), f"{c.where}: --out {out} was not written\n{output}"
    finally:
        for cm in reversed(servers):
            cm.__exit__(None, None, None)


@pytest.mark.parametrize("commands", [
    pytest.param(commands, id=f"{page.relative_to(ROOT)}:{line}")
    for page, line, commands in BLOCKS if any(c.rule() != "exempt" for c in commands)])
def test_block_runs(commands, checkout, zero_server, tmp_path):
    if not pathlib.Path(BINARY).is_file():
        pytest.fail(f"{BINARY}: no axisbench binary (build first, or set AXISBENCH_BINARY)")
    workdir = tmp_path / "checkout"
    shutil.copytree(checkout, workdir, symlinks=True)
    run_block(commands, workdir, zero_server)


# --- the pages' text -------------------------------------------------------------------------

LINKED = PAGES + [ROOT / "results/README.md", ROOT / "experiments/README.md",
                  ROOT / "tasks/README.md"]


def slug(heading):
    """GitHub's anchor of a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(page):
    return {slug(m[1]) for m in re.finditer(r"^#+ (.*)$", page.read_text(), re.M)}


def test_links_resolve():
    bad = []
    for page in LINKED:
        text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"^[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            if not dest.exists():
                bad.append(f"{page.relative_to(ROOT)}: {target}: no such file")
            elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
                bad.append(f"{page.relative_to(ROOT)}: {target}: no such heading")
    assert not bad, "\n".join(bad)


def test_no_issue_numbers_in_the_pages():
    bad = []
    for page in PAGES + [ROOT / "results/README.md", ROOT / "experiments/README.md"]:
        # openpi's pull request #941 is a public reference (it may break across two lines).
        text = re.sub(r"pull\s+request\s+#941", lambda m: "\n" * m[0].count("\n"),
                      page.read_text())
        for n, line in enumerate(text.splitlines(), 1):
            if re.search(r"\bissues?\b|#[0-9]", line, re.I):
                bad.append(f"{page.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not bad, "\n".join(bad)


def test_results_readme_names_no_absolute_path():
    text = (ROOT / "results/README.md").read_text()
    found = re.findall(r"(?:^|[\s`(\"'])(/[A-Za-z][\w.-]*/[^\s`)\"']*)", text)
    assert not found, f"results/README.md: absolute paths {found}; write them repo-relative"
