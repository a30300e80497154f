"""Runs a study file end to end: demonstrations, training, evaluation, summary.

    scripts/experiments/run.py experiments/<study>.json [--quick] [--out DIR] [--cache DIR]
        [--binary AXISBENCH] [--workers N] [--dry-run] [--tasks T[,T...]] [--seeds S[,S...]]
        [--variants V[,V...]]
    scripts/experiments/run.py experiments/<study>.json --merge PART [PART ...] [--out DIR]

Every stage is cached under --cache (default results/.cache, gitignored) by the digest of what
it depends on: a dataset by its recipe, the task file and the harness sources (src/, include/,
robots/, tasks/assets/); a checkpoint by its dataset's content (the digest of the recorded
episodes, study.dataset_digest: a harness edit re-records the demonstrations, and where they come
out the same the checkpoints trained on them are found again), the variant's views, cues and
training settings, the seed and the training scripts; an evaluation run by the checkpoint's key
(or the reference server's arguments), the effective sweep, the task file, the harness sources
and the server script; a suite run (a study's `suite`) by the suite's sha256, its axes and shard,
the routed checkpoints' keys, the harness sources and the server script. A stage whose key has
a finished entry is skipped; an evaluation killed
half-way resumes from its episodes.jsonl. Results of different settings never share an entry,
and several studies share what they have in common (the calibration study reuses the
novel-position checkpoints).

Writes --out (default results/<study>, or results/tmp/<study>_quick with --quick):
summary.md, summary.json (every rate with its count and 95% Wilson interval, per training seed
and pooled), stages.json (each stage's key, whether it ran, its wall time), and the figures
(success bars, pooled heatmaps per variant, difference heatmaps of the `compare` pairs).
--quick applies the study's `quick` patch (a few demos, one epoch, one seed, a tiny sweep) so
that CI runs every study file end to end in seconds. --tasks runs only some of a study's tasks
(the same stages, so the same cache entries: a long study runs a task at a time and the full run
afterwards finds every stage cached). --merge joins the output folders of such parts into the
study's summary without their caches (parts run in different sessions or on different machines:
every part's settings are checked against the study file). experiments/README.md documents the
keys.
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

from axisbench.experiments import study as study_mod
from axisbench.experiments import summarize
from axisbench.paths import ROOT, STAGE_RECORD
from axisbench.serve.launch import ReferenceServer, ServerError, log_tail

PY = "/usr/bin/python3"
HARNESS_SOURCES = ("CMakeLists.txt", "src", "include", "robots", "tasks/assets")
PACKAGE = "python/axisbench/"
TRAIN_SCRIPTS = tuple(PACKAGE + m for m in ("train_bc.py", "bc_model.py", "cue_format.py",
                                            "numerics.py"))
# The server: its package (every module, so a new one is counted) and the modules it uses.
SERVER_PACKAGE = PACKAGE + "serve"
SERVER_SCRIPTS = tuple(PACKAGE + m for m in ("protocol.py", "paths.py", "bc_model.py",
                                             "cue_format.py", "numerics.py"))
# Only Diffusion Policy stages depend on dp_model.py: its edits leave BC caches alone.
DP_SCRIPTS = (PACKAGE + "dp_model.py",)
DONE = STAGE_RECORD  # paths.portable names a stage's files by it


class StageError(Exception):
    pass


def run_logged(cmd, log, cwd=ROOT):
    """Runs cmd with stdout and stderr appended to `log`; raises StageError with the log's tail."""
    with open(log, "a") as f:
        f.write("$ " + " ".join(map(str, cmd)) + "\n")
        f.flush()
        proc = subprocess.run([str(c) for c in cmd], stdout=f, stderr=subprocess.STDOUT, cwd=cwd,
                              env={**os.environ, "AXISBENCH_ROOT": str(ROOT)})
    if proc.returncode != 0:
        raise StageError(f"{cmd[0]} {cmd[1]} exited {proc.returncode}; {log}:\n{log_tail(log)}")


def source_commit():
    """The checkout's commit, "+modified" when tracked files differ from it; None outside git."""
    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=12", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain",
                                "--untracked-files=no"], capture_output=True, text=True,
                               check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return head + ("+modified" if dirty else "")


SOURCE_COMMIT = source_commit()


class Stage:
    def __init__(self, kind, name, key, directory, action, meta, deps=()):
        self.kind, self.name, self.key, self.dir = kind, name, key, directory
        self.action, self.meta, self.deps = action, meta, list(deps)
        self.ran, self.wall_s = False, None

    @property
    def done(self):
        return (self.dir / DONE).exists()

    def finish(self, wall_s, extra=None):
        record = {"kind": self.kind, "name": self.name, "key": self.key, "wall_s": wall_s,
                  "commit": SOURCE_COMMIT, "meta": self.meta, **(extra or {})}
        tmp = self.dir / (DONE + ".tmp")
        tmp.write_text(json.dumps(record, indent=1))
        tmp.replace(self.dir / DONE)

    def recorded(self):
        return json.loads((self.dir / DONE).read_text())


class Runner:
    def __init__(self, study, cache, binary, workers, batch=4):
        self.study, self.cache, self.binary, self.workers = study, cache, binary, workers
        self.batch = batch
        self.harness = study_mod.tree_digest(HARNESS_SOURCES)
        self.train_digest = study_mod.key(*[study_mod.file_digest(p) for p in TRAIN_SCRIPTS])
        self.server_digest = study_mod.key(study_mod.tree_digest((SERVER_PACKAGE,), (".py",)),
                                           *[study_mod.file_digest(p) for p in SERVER_SCRIPTS])
        self.dp_digest = study_mod.key(*[study_mod.file_digest(p) for p in DP_SCRIPTS])
        self.plan()

    def data_key(self, ds):
        """What a checkpoint is keyed by for dataset stage `ds`: its content digest once it is
        recorded; before, a placeholder (the stage's own key), and the plan is made again after
        the demonstrations (self.pending)."""
        if not ds.done:
            self.pending = True
            return ("recipe", ds.key)
        record = ds.recorded()
        if "content" in record:
            return ("content", record["content"])
        stored = ds.dir / "content.json"  # recorded before the runner kept the digest
        if not stored.exists():
            stored.write_text(json.dumps(study_mod.dataset_digest(ds.dir / "demos.hdf5")))
        return ("content", json.loads(stored.read_text()))

    # ---- the plan: every stage with its key, before anything runs ----
    def add(self, kind, name, key, action, meta, deps=()):
        same = next((s for s in self.stages if s.kind == kind and s.key == key), None)
        if same is not None:  # e.g. a DP's frozen encoder that is also a BC variant
            return same
        d = self.cache / kind / key
        s = Stage(kind, name, key, d, action, meta, deps)
        self.stages.append(s)
        return s

    def plan(self):
        st = self.study
        self.stages, self.pending = [], False
        self.datasets, self.models, self.runs, self.suite_runs = {}, {}, {}, {}
        for name, recipe in st["datasets"].items():
            k = study_mod.key("dataset", recipe, study_mod.file_digest(recipe["task"]), self.harness)
            self.datasets[name] = self.add("demos", f"demos {name} ({recipe['episodes']} episodes)",
                                           k, self.make_demos, {"dataset": name, "recipe": recipe})
        self.snapshot_steps = {}  # (variant, seed) -> the step of the snapshot it evaluates
        shared = {}  # (base variant, seed) -> a multi-task variant's one model stage
        for v in st["variants"]:
            for seed in st["seeds"]:
                ds = self.datasets[v["dataset"]]
                if "snapshot_of" in v:
                    continue
                if v.get("multitask"):
                    if (v["base"], seed) not in shared:
                        shared[(v["base"], seed)] = self.plan_multitask(v, seed)
                    self.models[(v["name"], seed)] = shared[(v["base"], seed)]
                    continue
                if v["train"].get("policy", "bc") == "dp":
                    self.models[(v["name"], seed)] = self.plan_dp(v, seed, ds)
                    continue
                k = study_mod.key("model", self.data_key(ds), v["views"], v["cues"], v["train"],
                                  seed, self.train_digest)
                self.models[(v["name"], seed)] = self.add(
                    "models", f"train {v['name']} seed {seed}", k, self.train,
                    {"variant": v["name"], "seed": seed, "dataset": ds.key})
        for v in (v for v in st["variants"] if "snapshot_of" in v):
            of = next(x for x in st["variants"] if x["name"] == v["snapshot_of"])
            for seed in st["seeds"]:
                self.models[(v["name"], seed)] = self.models[(of["name"], seed)]
                if v["train"]["steps"] < of["train"]["steps"]:
                    self.snapshot_steps[(v["name"], seed)] = v["train"]["steps"]
        for e in st["evals"]:
            for v in st["variants"]:
                if v["name"] not in e["variants"]:
                    continue
                sweep = self.sweep_for(e, v)
                task = st["datasets"][v["dataset"]]["task"]
                for seed in st["seeds"]:
                    m = self.models[(v["name"], seed)]
                    snap = self.snapshot_steps.get((v["name"], seed))
                    k = study_mod.key("run", m.key, sweep, study_mod.file_digest(task),
                                      self.harness, self.server_digest,
                                      *([("snapshot", snap)] if snap else []))
                    self.runs[(e["name"], v["name"], seed)] = self.add(
                        "runs", f"eval {e['name']} {v['name']} seed {seed}", k, self.evaluate,
                        {"eval": e["name"], "variant": v["name"], "seed": seed, "model": m.key,
                         "task": task, "sweep": sweep}, deps=[m])
            for r in st["references"]:
                if e["name"] not in r["evals"]:
                    continue
                sweep = study_mod.deep_merge(e["sweep_json"],
                                             {"observation": {"privileged": r["privileged"]}})
                k = study_mod.key("reference", r["server"], sweep, study_mod.file_digest(r["task"]),
                                  self.harness, self.server_digest)
                self.runs[(e["name"], r["name"], None)] = self.add(
                    "runs", f"eval {e['name']} {r['name']}", k, self.evaluate,
                    {"eval": e["name"], "variant": r["name"], "seed": None, "server": r["server"],
                     "task": r["task"], "sweep": sweep})

        if "suite" in st:
            self.plan_suite(st["suite"])
        self.order()

    def order(self):
        """The demonstrations first, then each checkpoint followed by the evaluations whose last
        checkpoint it is, so that a run's results, and a suite's scorecard, come as soon as
        their checkpoints do (a study cut short has finished what it could); the reference
        servers' runs last. Checkpoints go by training seed, then by variant (a study with tasks:
        its own variant, every task's checkpoint of it together). The order changes no result."""
        bases = list(dict.fromkeys(v.get("base", v["name"]) for v in self.study["variants"]))
        base_of = {v["name"]: v.get("base", v["name"]) for v in self.study["variants"]}
        seeds = self.study["seeds"]
        models = [s for s in self.stages if s.kind == "models"]
        models.sort(key=lambda m: (seeds.index(m.meta["seed"]),
                                   bases.index(base_of[m.meta["variant"]])))  # a stable sort
        after = {id(m): [] for m in models}
        last = []
        for s in self.stages:
            if s.kind in ("runs", "suites"):
                deps = [m for m in s.deps if id(m) in after]
                if deps:
                    after[id(max(deps, key=models.index))].append(s)
                else:
                    last.append(s)
        self.stages = ([s for s in self.stages if s.kind == "demos"] +
                       [x for m in models for x in [m] + after[id(m)]] + last)

    def plan_suite(self, suite):
        """One stage per base variant and seed: its per-task checkpoints on the frozen suite."""
        bases = []
        for v in self.study["variants"]:
            if v["base"] not in bases:
                bases.append(v["base"])
        for base in bases:
            first = next(v for v in self.study["variants"] if v["base"] == base)
            for seed in self.study["seeds"]:
                routes = {t: f"{t}{study_mod.TASK_SEP}{base}" for t in suite["tasks"]}
                models = [(t, self.models[(n, seed)].key,
                           self.snapshot_steps.get((n, seed))) for t, n in routes.items()]
                k = study_mod.key("suite", suite["sha256"], suite["axes"], suite.get("shard"),
                                  models, self.harness, self.server_digest)
                self.suite_runs[(base, seed)] = self.add(
                    "suites", f"suite {suite['name']} {base} seed {seed}", k, self.run_suite,
                    {"variant": base, "label": first["variant_label"], "seed": seed,
                     "routes": routes, "policy": first["train"].get("policy", "bc")},
                    deps=[self.models[(n, seed)] for n in routes.values()])

    def plan_multitask(self, v, seed):
        """A multi-task variant's one model: every task's dataset (each once, in task order),
        the variant's settings (the same for every task: study.py refuses per-task ones)."""
        keys = list(dict.fromkeys(self.datasets[x["dataset"]].key for x in self.study["variants"]
                                  if x.get("base") == v["base"]))
        by_key = {d.key: d for d in self.datasets.values()}
        k = study_mod.key("model", [self.data_key(by_key[x]) for x in keys], v["views"],
                          v["cues"], v["train"], seed, self.train_digest, "multitask")
        return self.add("models", f"train {v['base']} (multi-task, {len(keys)} datasets) seed "
                        f"{seed}", k, self.train,
                        {"variant": v["name"], "seed": seed, "datasets": keys})

    def plan_dp(self, v, seed, ds):
        """A Diffusion Policy's stage; with frozen_encoder, first the BC model whose encoders it
        freezes (keyed as a BC variant with those settings would be, so it is shared)."""
        encoder = None
        frozen = v["train"].get("frozen_encoder")
        if frozen is not None:
            bk = study_mod.key("model", self.data_key(ds), v["views"], v["cues"], frozen, seed,
                               self.train_digest)
            encoder = self.add("models", f"train {v['name']} encoder (bc) seed {seed}", bk,
                               self.train, {"variant": v["name"], "seed": seed,
                                            "dataset": ds.key, "settings": frozen})
        k = study_mod.key("model", self.data_key(ds), v["views"], v["cues"], v["train"], seed,
                          self.train_digest, self.dp_digest, encoder and encoder.key)
        return self.add("models", f"train {v['name']} seed {seed}", k, self.train,
                        {"variant": v["name"], "seed": seed, "dataset": ds.key,
                         "encoder": encoder and encoder.key})

    def model_path(self, variant, seed):
        """The checkpoint a variant's evaluation serves: its model, or a snapshot of another's
        (train_bc.snapshot_path's name)."""
        d = self.models[(variant, seed)].dir
        step = self.snapshot_steps.get((variant, seed))
        return d / (f"model_step{step}.pt" if step else "model.pt")

    @staticmethod
    def sweep_for(e, v):
        return study_mod.deep_merge(e["sweep_json"], v["sweep"])

    # ---- stage actions ----
    def make_demos(self, stage):
        r = stage.meta["recipe"]
        out = stage.dir / "demos.hdf5"
        cmd = [self.binary, "demo", "--task", r["task"], "--episodes", r["episodes"],
               "--seed", r["seed"], "--workers", min(r["workers"], self.workers), "--out", out,
               "--facts", stage.dir / "demo.json"]
        if r.get("azimuths"):
            cmd += ["--azimuths", ",".join(f"{a:g}" for a in r["azimuths"])]
        if r.get("cues"):
            cmd += ["--cues", ",".join(r["cues"])]
        run_logged(cmd, stage.dir / "log.txt")
        run_logged([PY, ROOT / "scripts/inspect_demos.py", out], stage.dir / "log.txt")
        return {"expert": summarize.read.demo_facts(stage.dir / "demo.json"),
                "content": study_mod.dataset_digest(out)}

    def train(self, stage):
        v = next(x for x in self.study["variants"] if x["name"] == stage.meta["variant"])
        by_key = {d.key: d for d in self.datasets.values()}
        demos = [by_key[k].dir / "demos.hdf5"
                 for k in stage.meta.get("datasets", [self.datasets[v["dataset"]].key])]
        out = stage.dir / "model.pt"
        cmd = [PY, ROOT / "scripts/train_bc.py", *demos, "--out", out, "--seed", stage.meta["seed"],
               "--views", ",".join(v["views"]), "--cache", self.cache / "preprocessed"]
        if v["cues"]:
            cmd += ["--cues", ",".join(v["cues"])]
        settings = dict(stage.meta.get("settings", v["train"]))  # a DP's encoder: its BC's
        if "snapshots" in settings:  # (--quick trains fewer steps than the snapshots')
            settings["snapshots"] = [k for k in settings["snapshots"]
                                     if k < settings.get("steps", 0)]
            if not settings["snapshots"]:
                del settings["snapshots"]
        if settings.pop("frozen_encoder", None) is not None:
            cmd += ["--encoder", f"frozen:{self.cache / 'models' / stage.meta['encoder']}"
                                 f"/model.pt"]
        for k, val in sorted(settings.items()):
            cmd += ["--" + k.replace("_", "-"),
                    ",".join(map(str, val)) if isinstance(val, list) else val]
        run_logged(cmd, stage.dir / "log.txt")
        facts = json.loads(out.with_suffix(".json").read_text())
        return {"train": summarize.read.train_facts(facts)}

    def evaluate(self, stage):
        m = stage.meta
        sweep_file = stage.dir / "sweep.json"
        sweep_file.write_text(json.dumps(m["sweep"], indent=1))
        cues = []
        if m["seed"] is None:
            server_args = m["server"]
        else:
            v = next(x for x in self.study["variants"] if x["name"] == m["variant"])
            cues = v["cues"]
            # One pass per entry: a batch answers as each observation alone, so an outcome does
            # not depend on --batch (and it is not in the stage's key).
            server_args = ["--policy", v["train"].get("policy", "bc"), "--checkpoint",
                           str(self.model_path(m["variant"], m["seed"])), "--batch-invariant"]
        if self.batch > 1:
            server_args = server_args + ["--max-batch", str(self.batch)]
        server, stats = self.serve(stage, server_args)
        with server:
            run_logged([self.binary, "eval", "--task", m["task"], "--sweep", sweep_file,
                        "--policy", server.url, "--out", stage.dir / "run",
                        "--workers", self.workers, "--batch", self.batch, "--quiet"] +
                       (["--cues", ",".join(cues)] if cues else []), stage.dir / "log.txt")
        served = {} if m["seed"] is None else \
            {"model_file": self.model_path(m["variant"], m["seed"]).name}
        return {"serve": summarize.read.serve_facts(json.loads(stats.read_text())), **served}

    @staticmethod
    def serve(stage, server_args):
        """(a started serve_policy.py with `server_args`, logging to the stage's serve.log, the
        path its --stats land at when it stops)."""
        serve_log, stats = stage.dir / "serve.log", stage.dir / "serve.json"
        serve_log.unlink(missing_ok=True)
        try:
            return ReferenceServer(server_args + ["--stats", str(stats)], serve_log), stats
        except ServerError as e:
            raise StageError(str(e)) from None

    def run_suite(self, stage):
        """serve_policy.py --route TASK=CHECKPOINT for each of the suite's tasks, `axisbench
        suite run` against it, then `suite score` under the variant's label."""
        m, suite = stage.meta, self.study["suite"]
        server_args = ["--policy", m["policy"], "--batch-invariant",
                       "--max-batch", str(self.batch)]
        for task, variant in m["routes"].items():
            server_args += ["--route", f"{task}={self.model_path(variant, m['seed'])}"]
        server, stats = self.serve(stage, server_args)
        run_dir = stage.dir / "run"
        with server:
            # as the study names it (relative to the checkout, the cwd): the card records it
            run_logged([self.binary, "suite", "run", "--suite", suite["file"],
                        "--policy", server.url, "--out", run_dir, "--workers", self.workers,
                        "--batch", self.batch, "--quiet", "--axes", ",".join(suite["axes"])] +
                       (["--shard", suite["shard"]] if "shard" in suite else []),
                       stage.dir / "log.txt")
        run_logged([self.binary, "suite", "score", run_dir, "--label",
                    f"{m['label']} (seed {m['seed']})"], stage.dir / "log.txt")
        routed = json.loads(stats.read_text()).get("routes", {})
        return {"serve": {t: summarize.read.serve_facts(r) for t, r in routed.items()}}

    # ---- execution ----
    def execute(self, dry_run=False):
        todo = [s for s in self.stages if not s.done]
        total = len(self.stages)
        waiting = sum(not d.done for d in self.datasets.values())
        print(f"run: {self.study['name']}{' (quick)' if self.study['quick_mode'] else ''}: "
              f"{total} stages, {total - len(todo)} cached, {len(todo)} to run"
              + (f" (checkpoints are keyed by their data: what is cached of them is known once "
                 f"{waiting} datasets are recorded)" if self.pending else ""), flush=True)
        if dry_run:
            for i, s in enumerate(self.stages, 1):
                print(f"[{i:>3}/{total}] {s.name}: {'cached' if s.done else 'to run'} ({s.key})")
            return
        spent = {}  # kind -> wall seconds of the stages run now
        i = 0
        while i < len(self.stages):
            s = self.stages[i]
            i += 1
            if s.kind != "demos" and self.pending:  # every dataset is recorded: key by content
                ran = {x.key: (x.ran, x.wall_s) for x in self.stages if x.kind == "demos"}
                self.plan()
                for x in self.stages:
                    x.ran, x.wall_s = ran.get(x.key, (x.ran, x.wall_s))
                s = self.stages[i - 1]  # the demonstrations come first in either plan
                found = sum(x.done for x in self.stages[i - 1:])
                print(f"run: the datasets are recorded; {found} of the later stages are cached",
                      flush=True)
            if s.done:
                s.wall_s = s.recorded()["wall_s"]
                print(f"[{i:>3}/{total}] {s.name}: cached ({s.wall_s:.1f} s when run)", flush=True)
                continue
            s.dir.mkdir(parents=True, exist_ok=True)
            t0 = time.monotonic()
            extra = s.action(s)
            s.wall_s = time.monotonic() - t0
            s.ran = True
            s.finish(s.wall_s, extra)
            spent.setdefault(s.kind, []).append(s.wall_s)
            left = [x for x in self.stages[i:] if not x.done]
            eta = sum(self.estimate(x.kind, spent) for x in left)
            done_now = sum(len(v) for v in spent.values())
            rate = done_now / sum(sum(v) for v in spent.values()) * 60
            print(f"[{i:>3}/{total}] {s.name}: {s.wall_s:.1f} s; {rate:.1f} stages/min, "
                  f"{len(left)} left, ETA {eta / 60:.1f} min", flush=True)

    @staticmethod
    def estimate(kind, spent):
        if kind in spent:
            return sum(spent[kind]) / len(spent[kind])
        allv = [x for v in spent.values() for x in v]
        return sum(allv) / len(allv) if allv else 0.0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", type=pathlib.Path)
    p.add_argument("--quick", action="store_true", help="the study's tiny-scale quick patch")
    p.add_argument("--out", type=pathlib.Path, default=None)
    p.add_argument("--cache", type=pathlib.Path, default=ROOT / "results" / ".cache")
    p.add_argument("--binary", default=os.environ.get("AXISBENCH_BINARY",
                                                      str(ROOT / "build/src/app/axisbench")))
    p.add_argument("--workers", type=int, default=2, help="at most this many worker processes")
    p.add_argument("--batch", type=int, default=4,
                   help="observations per policy request in evaluations (axisbench eval --batch; "
                        "outcomes do not depend on it)")
    p.add_argument("--dry-run", action="store_true", help="list the stages and what is cached")
    p.add_argument("--tasks", default=None, metavar="T[,T...]",
                   help="only these of the study's tasks (a study run in parts; the summary "
                        "goes to results/tmp/<study>_<tasks>)")
    p.add_argument("--seeds", default=None, metavar="S[,S...]",
                   help="only these of the study's training seeds (a study run a seed at a "
                        "time, its suite runs included; the summary goes to "
                        "results/tmp/<study>_seeds<S>)")
    p.add_argument("--variants", default=None, metavar="V[,V...]",
                   help="only these of the study's variants (a study run a variant at a time, "
                        "its suite runs included; the summary goes to results/tmp/<study>_<V>)")
    p.add_argument("--merge", nargs="+", type=pathlib.Path, default=None, metavar="PART",
                   help="run nothing: join the summaries of the study's parts (output folders "
                        "of --tasks runs, perhaps from other machines) into one, in --out")
    args = p.parse_args(argv)
    if args.merge and (args.tasks, args.seeds, args.variants) != (None, None, None):
        p.error("--merge joins the parts of the whole study: leave out --tasks, --seeds and "
                "--variants")
    variants = [v for v in args.variants.split(",") if v] if args.variants is not None else None
    only = [t for t in args.tasks.split(",") if t] if args.tasks is not None else None
    try:
        seeds = None if args.seeds is None else [int(x) for x in args.seeds.split(",") if x]
    except ValueError:
        p.error(f"--seeds: expected integers separated by commas, got '{args.seeds}'")
    try:
        st = study_mod.load_study(args.study, quick=args.quick, only_tasks=only,
                                  only_seeds=seeds, only_variants=variants)
    except study_mod.StudyError as e:
        print(f"run: {e}", file=sys.stderr)
        return 2
    if not pathlib.Path(args.binary).is_file():
        print(f"run: no axisbench binary at {args.binary} (run scripts/build.sh)", file=sys.stderr)
        return 2
    part = "_".join([st["name"]] + (["+".join(only)] if only else []) +
                    (["+".join(variants)] if variants else []) +
                    ([f"seeds{'+'.join(map(str, seeds))}"] if seeds is not None else []))
    out = args.out or (ROOT / "results" / "tmp" / f"{part}_quick" if args.quick
                       else ROOT / "results" / "tmp" / part if part != st["name"]
                       else ROOT / "results" / st["name"])
    if args.merge:
        try:
            summarize.merge(st, args.merge, out, str(pathlib.Path(args.binary).resolve()))
        except summarize.MergeError as e:
            print(f"run: --merge: {e}", file=sys.stderr)
            return 2
        print(f"run: {len(args.merge)} parts joined: {out / 'summary.md'}")
        return 0
    cache = args.cache.resolve()
    t0 = time.monotonic()
    if args.batch < 1:
        p.error("--batch must be at least 1")
    runner = Runner(st, cache, str(pathlib.Path(args.binary).resolve()), args.workers, args.batch)
    try:
        runner.execute(dry_run=args.dry_run)
    except StageError as e:
        print(f"run: error: {e}", file=sys.stderr)
        return 1
    if args.dry_run:
        return 0
    t1 = time.monotonic()
    summarize.write(st, runner, out, str(pathlib.Path(args.binary).resolve()))
    by_kind = {}
    for s in runner.stages:
        by_kind.setdefault(s.kind, [0, 0.0, 0])
        by_kind[s.kind][0] += 1
        by_kind[s.kind][2] += s.ran
        if s.ran:
            by_kind[s.kind][1] += s.wall_s
    print(f"run: done in {time.monotonic() - t0:.1f} s (summary {time.monotonic() - t1:.1f} s); "
          + "; ".join(f"{k}: {n} stages, {r} run now in {w:.1f} s" for k, (n, w, r) in by_kind.items()))
    print(f"run: {out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
