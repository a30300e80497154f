"""Study files (experiments/*.json): loading, validation, the --quick patch and the cache keys.

A study declares datasets (demonstration recipes), model variants trained on them for every
training seed, evaluation sweeps, reference policies and comparisons; run.py executes it. The
keys are documented in experiments/README.md; this module is the one place that reads them.

A study with `tasks` crosses its variants with its tasks: variant v of task t becomes the
variant named "t-v" (TASK_SEP), trained on t's dataset with t's training settings and sweep
patch under v's own, so that every variant of a task shares that task's settings.
"""

import copy
import hashlib
import json
import pathlib

from axisbench.paths import ROOT

STUDY_KEYS = {"name", "title", "question", "datasets", "tasks", "train", "variants", "seeds",
              "evals", "references", "compare", "plots", "quick", "notes", "suite"}
TASK_KEYS = {"label", "dataset", "train", "sweep", "note"}
TASK_SEP = "-"
PLOT_KEYS = {"name", "title", "eval", "split", "x_label", "series"}
SPLITS = ("in_distribution", "novel", "novel_interior", "novel_exterior", "overall")
DATASET_KEYS = {"task", "episodes", "seed", "azimuths", "cues", "workers"}
# `steps` (gradient steps, instead of `epochs` passes) and `snapshots` (step counts) after which
# a run also writes its weights (a DP's EMA weights); a variant with `snapshot_of: V` trains
# nothing and is evaluated on V's snapshot at its own `steps`: one run's learning curve.
TRAIN_KEYS = {"epochs", "image_size", "batch_size", "lr", "weight_decay", "chunk", "channels",
              "hidden", "shift", "encoder", "ray_fusion", "threads", "steps", "snapshots",
              "snapshot_of"}
# Diffusion Policy (train_bc.py --policy dp): its options, and `frozen_encoder`, the BC training
# settings of the model whose encoders it freezes (the runner trains that model first).
DP_TRAIN_KEYS = {"policy", "warmup", "horizon", "n_action_steps", "obs_stride",
                 "down_dims", "train_timesteps", "inference_steps", "frozen_encoder"}
FROZEN_ENCODER_KEYS = TRAIN_KEYS - {"snapshots", "snapshot_of"}
POLICIES = ("bc", "dp")
VARIANT_KEYS = {"name", "label", "dataset", "views", "cues", "train", "sweep", "multitask"}
EVAL_KEYS = {"name", "label", "sweep", "overrides", "variants"}
REFERENCE_KEYS = {"name", "label", "server", "privileged", "evals", "task"}
QUICK_KEYS = {"datasets", "train", "seeds", "sweep", "suite"}
# `suite`: run each variant (and seed) on a frozen suite, its per-task checkpoints served by one
# server routed by the prompt (serve_policy.py --route); `shard` and `axes` as `suite run`'s;
# `share` {TASK: OTHER}: TASK's prompt is OTHER's, so OTHER's checkpoint answers TASK's episodes.
SUITE_KEYS = {"file", "shard", "axes", "share"}
VIEWS = ("front", "wrist")


class StudyError(Exception):
    """A study file that cannot be run; the message names the file and the key."""


def _check_keys(obj, allowed, where, required=()):
    if not isinstance(obj, dict):
        raise StudyError(f"{where}: expected an object")
    unknown = sorted(set(obj) - set(allowed))
    if unknown:
        raise StudyError(f"{where}: unknown key '{unknown[0]}' (allowed: {', '.join(sorted(allowed))})")
    for k in required:
        if k not in obj:
            raise StudyError(f"{where}: missing key '{k}'")


def _names(entries, where):
    names = [e["name"] for e in entries]
    for n in names:
        if not isinstance(n, str) or not n or not all(c.isalnum() or c in "_-" for c in n):
            raise StudyError(f"{where}: name {n!r} must be a non-empty [A-Za-z0-9_-] string")
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise StudyError(f"{where}: duplicate name '{sorted(dup)[0]}'")
    return names


def deep_merge(base, patch):
    """base with patch merged in: objects recursively, anything else replaced."""
    out = copy.deepcopy(base)
    for k, v in patch.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def resolve(path):
    p = pathlib.Path(path)
    return p if p.is_absolute() else ROOT / p


def load_study(path, quick=False, only_tasks=None, only_seeds=None, only_variants=None):
    """The study at `path`, validated, with defaults filled in and (quick) the quick patch
    applied; `only_tasks` (names) keeps those of its tasks and the datasets they use, so that a
    study runs a task at a time, and `only_seeds` those of its training seeds, so that it runs a
    seed at a time, and `only_variants` (the study's own variant names) those variants, so that
    it runs a variant at a time; comparisons and plots of the others are left out (each stage's
    cache key is the same either way). Raises StudyError."""
    path = pathlib.Path(path)
    try:
        raw = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise StudyError(f"{path}: {e}") from None
    w = str(path)
    _check_keys(raw, STUDY_KEYS, w, required=("name", "datasets", "variants", "seeds"))
    study = copy.deepcopy(raw)
    study.setdefault("title", study["name"])
    study.setdefault("question", "")
    study.setdefault("train", {})
    study.setdefault("references", [])
    study.setdefault("compare", [])
    study.setdefault("quick", {})
    study.setdefault("evals", [])
    _check_keys(study["train"], TRAIN_KEYS | DP_TRAIN_KEYS, f"{w}: train")
    _check_keys(study["quick"], QUICK_KEYS, f"{w}: quick")
    _check_keys(study["quick"].get("train", {}), TRAIN_KEYS | DP_TRAIN_KEYS, f"{w}: quick.train")
    _check_keys(study["quick"].get("datasets", {}), DATASET_KEYS, f"{w}: quick.datasets")

    if only_tasks is not None:
        if not isinstance(study.get("tasks"), dict):
            raise StudyError(f"{w}: --tasks: the study has no tasks")
        unknown = [t for t in only_tasks if t not in study["tasks"]]
        if unknown or not only_tasks:
            raise StudyError(f"{w}: --tasks: no task named '{(unknown or [''])[0]}' "
                             f"(the study has {', '.join(study['tasks'])})")
        study["tasks"] = {t: v for t, v in study["tasks"].items() if t in only_tasks}
        study.pop("suite", None)  # a part trains its tasks' models; the whole run runs the suite
        used = {v.get("dataset", t) for t, v in study["tasks"].items()}
        if isinstance(study["datasets"], dict):
            study["datasets"] = {d: r for d, r in study["datasets"].items() if d in used}
    if not isinstance(study["datasets"], dict) or not study["datasets"]:
        raise StudyError(f"{w}: datasets: expected a non-empty object of name -> recipe")
    for name, d in study["datasets"].items():
        where = f"{w}: datasets.{name}"
        _check_keys(d, DATASET_KEYS, where, required=("task", "episodes"))
        d.setdefault("seed", 0)
        d.setdefault("workers", 2)
        if not resolve(d["task"]).is_file():
            raise StudyError(f"{where}.task: no such file '{d['task']}'")
        if not isinstance(d["episodes"], int) or d["episodes"] < 1:
            raise StudyError(f"{where}.episodes: expected a positive integer")
        if quick:
            d.update(copy.deepcopy(study["quick"].get("datasets", {})))

    if not isinstance(study["seeds"], list) or not study["seeds"] or \
            not all(isinstance(s, int) and s >= 0 for s in study["seeds"]):
        raise StudyError(f"{w}: seeds: expected a non-empty list of non-negative integers")
    if quick and "seeds" in study["quick"]:
        study["seeds"] = list(study["quick"]["seeds"])
    if only_seeds is not None:
        unknown = [x for x in only_seeds if x not in study["seeds"]]
        if unknown or not only_seeds:
            raise StudyError(f"{w}: --seeds: no training seed {(unknown or [''])[0]} (the study "
                             f"has {', '.join(map(str, study['seeds']))})")
        study["seeds"] = [x for x in study["seeds"] if x in only_seeds]

    if not isinstance(study["variants"], list) or not study["variants"]:
        raise StudyError(f"{w}: variants: expected a non-empty list")
    for i, v in enumerate(study["variants"]):
        _check_keys(v, VARIANT_KEYS, f"{w}: variants[{i}]", required=("name",))
        _check_multitask(study, v, f"{w}: variants[{i}]")
    base_names = _names(study["variants"], f"{w}: variants")
    if only_variants is not None:
        unknown = [x for x in only_variants if x not in base_names]
        if unknown or not only_variants:
            raise StudyError(f"{w}: --variants: no variant named '{(unknown or [''])[0]}' (the "
                             f"study has {', '.join(base_names)})")
        study["variants"] = [v for v in study["variants"] if v["name"] in only_variants]
        for v in study["variants"]:
            of = v.get("train", {}).get("snapshot_of")
            if of is not None and of not in only_variants:
                raise StudyError(f"{w}: --variants: {v['name']} is a snapshot of {of}: keep both")
        for e in study["evals"]:
            if "variants" in e:
                e["variants"] = [n for n in e["variants"] if n in only_variants]
        study["compare"] = [c for c in study["compare"] if all(n in only_variants for n in c)]
        study["plots"] = []
        base_names = _names(study["variants"], f"{w}: variants")
    if "tasks" in study:
        study["variants"] = _cross_tasks(study, w)
    variant_names = _names(study["variants"], f"{w}: variants")
    only_dataset = next(iter(study["datasets"])) if len(study["datasets"]) == 1 else None
    for v in study["variants"]:
        where = f"{w}: variants.{v['name']}"
        v.setdefault("label", v["name"])
        v.setdefault("views", list(VIEWS))
        v.setdefault("cues", [])
        v.setdefault("sweep", {})
        if "dataset" not in v:
            if only_dataset is None:
                raise StudyError(f"{where}: missing key 'dataset' (the study has several)")
            v["dataset"] = only_dataset
        if v["dataset"] not in study["datasets"]:
            raise StudyError(f"{where}.dataset: no dataset named '{v['dataset']}'")
        if not v["views"] or any(x not in VIEWS for x in v["views"]):
            raise StudyError(f"{where}.views: a non-empty subset of {', '.join(VIEWS)}")
        if not isinstance(v["cues"], list) or not all(isinstance(c, str) for c in v["cues"]):
            raise StudyError(f"{where}.cues: expected a list of cue names")
        _check_keys(v.get("train", {}), TRAIN_KEYS | DP_TRAIN_KEYS, f"{where}.train")
        train = deep_merge(study["train"], v.get("train", {}))
        if quick:
            train = deep_merge(train, study["quick"].get("train", {}))
        v["train"] = train
        _check_policy(train, f"{where}.train", quick, study["quick"].get("train", {}))

    _check_snapshots(study, w, quick)

    if not isinstance(study["evals"], list) or not (study["evals"] or "suite" in raw):
        raise StudyError(f"{w}: evals: expected a non-empty list (or a suite)")
    for i, e in enumerate(study["evals"]):
        _check_keys(e, EVAL_KEYS, f"{w}: evals[{i}]", required=("name", "sweep"))
    _names(study["evals"], f"{w}: evals")
    for e in study["evals"]:
        where = f"{w}: evals.{e['name']}"
        e.setdefault("label", e["name"])
        e.setdefault("overrides", {})
        e.setdefault("variants", variant_names)
        e["variants"] = _expand(study, e["variants"])
        for n in e["variants"]:
            if n not in variant_names:
                raise StudyError(f"{where}.variants: no variant named '{n}'")
        sweep_path = resolve(e["sweep"])
        try:
            sweep = json.loads(sweep_path.read_text())
        except (OSError, json.JSONDecodeError) as err:
            raise StudyError(f"{where}.sweep: {err}") from None
        sweep = deep_merge(sweep, e["overrides"])
        if quick:
            sweep = deep_merge(sweep, study["quick"].get("sweep", {}))
        e["sweep_json"] = sweep

    eval_names = [e["name"] for e in study["evals"]]
    for i, r in enumerate(study["references"]):
        _check_keys(r, REFERENCE_KEYS, f"{w}: references[{i}]", required=("name", "server"))
    _names(study["references"], f"{w}: references")
    for r in study["references"]:
        where = f"{w}: references.{r['name']}"
        r.setdefault("label", r["name"])
        r.setdefault("privileged", False)
        r.setdefault("evals", eval_names)
        if r["name"] in variant_names:
            raise StudyError(f"{where}: the name is also a variant's")
        if not isinstance(r["server"], list) or not all(isinstance(a, str) for a in r["server"]):
            raise StudyError(f"{where}.server: expected a list of serve_policy.py arguments")
        for n in r["evals"]:
            if n not in eval_names:
                raise StudyError(f"{where}.evals: no eval named '{n}'")
        if "task" not in r:
            r["task"] = study["datasets"][next(iter(study["datasets"]))]["task"]

    for i, pair in enumerate(study["compare"]):
        if not (isinstance(pair, list) and len(pair) == 2 and
                all(p in variant_names or p in base_names for p in pair)):
            raise StudyError(f"{w}: compare[{i}]: expected [variant, variant] of known variants")
    if "tasks" in study:  # a pair of the variants' own names compares them within each task
        study["compare"] = [list(p) for pair in study["compare"] for p in
                            (zip(_expand(study, [pair[0]]), _expand(study, [pair[1]]))
                             if pair[0] in base_names else [pair])]
    study.setdefault("plots", [])
    for i, pl in enumerate(study["plots"]):
        where = f"{w}: plots[{i}]"
        _check_keys(pl, PLOT_KEYS, where, required=("name", "eval", "series"))
        pl.setdefault("title", pl["name"])
        pl.setdefault("split", "novel")
        pl.setdefault("x_label", "")
        if pl["eval"] not in eval_names:
            raise StudyError(f"{where}.eval: no eval named '{pl['eval']}'")
        if pl["split"] not in SPLITS:
            raise StudyError(f"{where}.split: one of {', '.join(SPLITS)}")
        for j, se in enumerate(pl["series"]):
            _check_keys(se, {"label", "points"}, f"{where}.series[{j}]", required=("label", "points"))
            for pt in se["points"]:
                if not (isinstance(pt, list) and len(pt) == 2 and pt[0] in variant_names):
                    raise StudyError(f"{where}.series[{j}].points: expected [variant, x] of "
                                     f"known variants, got {pt!r}")
    _names(study["plots"], f"{w}: plots")
    if "suite" in study:
        study["suite"] = _check_suite(study, w, quick)
    study["quick_mode"] = bool(quick)
    study["file"] = str(path)
    return study


def _check_suite(study, w, quick):
    """The study's `suite`, validated: a frozen suite file whose tasks are all the study's
    tasks (each recorded from tasks/TASK.json, the file serve_policy.py --route reads the
    task's prompt from), less those `share` answers with another task's checkpoint (their
    prompts must be equal; two routed tasks with one prompt are an error); with the suite's
    sha256 and `tasks`, the tasks each variant routes a checkpoint of."""
    where = f"{w}: suite"
    spec = study["suite"]
    _check_keys(spec, SUITE_KEYS, where, required=("file",))
    if quick:
        _check_keys(study["quick"].get("suite", {}), SUITE_KEYS, f"{w}: quick.suite")
        spec = deep_merge(spec, study["quick"].get("suite", {}))
    if "tasks" not in study:
        raise StudyError(f"{where}: a suite routes per-task checkpoints: the study needs tasks")
    path = resolve(spec["file"])
    frozen = path.with_name(path.stem + ".frozen.json")
    try:
        suite = json.loads(path.read_text())
        sha = json.loads(frozen.read_text())["sha256"]
    except (OSError, json.JSONDecodeError, KeyError) as e:
        raise StudyError(f"{where}.file: not a frozen suite ({e}; axisbench suite freeze "
                         f"--suite {spec['file']})") from None
    axes = spec.get("axes", list(suite.get("axes", {})))
    if not isinstance(axes, list) or any(a not in suite.get("axes", {}) for a in axes):
        raise StudyError(f"{where}.axes: a list of the suite's axes "
                         f"({', '.join(suite.get('axes', {}))})")
    suite_tasks = []
    for a in axes:
        suite_tasks += [t for t in suite["axes"][a]["tasks"] if t not in suite_tasks]
    share = spec.get("share", {})
    every_task = {t for a in suite["axes"].values() for t in a.get("tasks", [])}
    if not isinstance(share, dict) or any(k not in every_task for k in share):
        raise StudyError(f"{where}.share: an object TASK -> OTHER of the suite's tasks")
    tasks = list(dict.fromkeys(share.get(t, t) for t in suite_tasks))  # those with checkpoints
    prompts = {}
    for t in list(share) + tasks:
        try:
            prompts[t] = json.loads(resolve(f"tasks/{t}.json").read_text())["instruction"]
        except (OSError, json.JSONDecodeError, KeyError) as e:
            raise StudyError(f"{where}: task '{t}': no instruction in tasks/{t}.json ({e})") from None
    for t, other in share.items():
        if prompts[t] != prompts[other]:
            raise StudyError(f"{where}.share.{t}: its prompt {prompts[t]!r} is not {other}'s "
                             f"({prompts[other]!r}): its episodes would reach no route")
    for i, t in enumerate(tasks):
        same = next((u for u in tasks[:i] if prompts[u] == prompts[t]), None)
        if same is not None:
            raise StudyError(f"{where}: the suite's tasks '{same}' and '{t}' share the prompt "
                             f"{prompts[t]!r}, so one server routed by the prompt answers both "
                             f"with one checkpoint: say which in suite.share")
    for t in tasks:
        if t not in study["tasks"]:
            raise StudyError(f"{where}: the suite's task '{t}' is not one of the study's tasks")
        task_file = study["datasets"][study["tasks"][t]["dataset"]]["task"]
        if resolve(task_file) != resolve(f"tasks/{t}.json"):
            raise StudyError(f"{where}: task '{t}' is recorded from {task_file}, not "
                             f"tasks/{t}.json, whose prompt the suite sends")
    if not study["evals"]:  # the tasks serve only the suite: train none it does not run
        study["tasks"] = {t: x for t, x in study["tasks"].items() if t in tasks}
        study["variants"] = [v for v in study["variants"] if v["task_name"] in tasks]
        names = {v["name"] for v in study["variants"]}
        study["compare"] = [p for p in study["compare"] if set(p) <= names]
        used = {v["dataset"] for v in study["variants"]}
        study["datasets"] = {d: r for d, r in study["datasets"].items() if d in used}
    if "shard" in spec and not (isinstance(spec["shard"], str) and spec["shard"].count("/") == 1):
        raise StudyError(f"{where}.shard: expected \"i/N\"")
    return {**spec, "axes": axes, "tasks": tasks, "share": share, "sha256": sha,
            "name": suite.get("name", "")}


def _check_policy(train, where, quick, quick_train):
    """A variant's resolved training settings: the policy, and a DP's frozen encoder's BC
    settings (with --quick the quick patch's BC keys apply to them as well)."""
    policy = train.get("policy", "bc")
    if policy not in POLICIES:
        raise StudyError(f"{where}.policy: {policy!r} is not one of {', '.join(POLICIES)}")
    dp_only = sorted(k for k in DP_TRAIN_KEYS - {"policy"} if k in train)
    if policy == "bc" and dp_only:
        raise StudyError(f"{where}.{dp_only[0]}: a Diffusion Policy key (set policy: dp)")
    frozen = train.get("frozen_encoder")
    if frozen is not None:
        _check_keys(frozen, FROZEN_ENCODER_KEYS, f"{where}.frozen_encoder")
        if quick:
            train["frozen_encoder"] = deep_merge(
                frozen, {k: v for k, v in quick_train.items() if k in FROZEN_ENCODER_KEYS})


def _check_multitask(study, v, where):
    """`multitask: true`: one BC model for all of the study's tasks, trained on all their
    datasets and reading the prompt (train_bc.py with several files), evaluated on each task.
    It needs `tasks`, none of which may set its own training settings (one model has one)."""
    if "multitask" not in v:
        return
    if not isinstance(v["multitask"], bool):
        raise StudyError(f"{where}.multitask: true or false")
    if not v["multitask"]:
        return
    if "tasks" not in study:
        raise StudyError(f"{where}.multitask: a multi-task variant needs the study's tasks")
    for t, spec in study["tasks"].items():
        if isinstance(spec, dict) and spec.get("train"):
            raise StudyError(f"{where}.multitask: tasks.{t}.train: one model for every task "
                             f"has one training setting (set it on the variant)")
    if v.get("train", {}).get("policy", study["train"].get("policy", "bc")) != "bc":
        raise StudyError(f"{where}.multitask: a multi-task model is a bc policy")


def _check_snapshots(study, w, quick):
    """Each `snapshots` list holds step counts below the variant's integer `steps` (with --quick,
    whose patch shortens the training, the runner drops those past it). Each `snapshot_of` names
    a variant (of the same task) of the same policy, views and cues that trains itself and
    writes a snapshot at this variant's `steps`, or has as many steps."""
    by_name = {v["name"]: v for v in study["variants"]}
    for v in study["variants"]:
        snaps = v["train"].get("snapshots")
        if snaps is not None:
            where = f"{w}: variants.{v['name']}.train.snapshots"
            steps = v["train"].get("steps")
            if not isinstance(steps, int) or not isinstance(snaps, list) or \
                    not all(isinstance(k, int) and k >= 1 for k in snaps):
                raise StudyError(f"{where}: positive integer step counts, with an integer "
                                 f"'steps'")
            if not quick and any(k >= steps for k in snaps):
                raise StudyError(f"{where}: {max(snaps)} is not below the run's {steps} steps")
    for v in study["variants"]:
        of = v["train"].get("snapshot_of")
        if of is None:
            continue
        where = f"{w}: variants.{v['name']}.train.snapshot_of"
        if "task_name" in v:
            of = f"{v['task_name']}{TASK_SEP}{of}"
        target = by_name.get(of)
        if target is None or "snapshot_of" in target["train"] or \
                target["train"].get("policy", "bc") != v["train"].get("policy", "bc"):
            raise StudyError(f"{where}: no variant '{of}' of this policy that trains itself")
        if (target["views"], target["cues"], target["dataset"], target.get("multitask")) != \
                (v["views"], v["cues"], v["dataset"], v.get("multitask")):
            raise StudyError(f"{where}: '{of}' has other views, cues or data")
        step, last = v["train"].get("steps"), target["train"].get("steps")
        if not isinstance(step, int) or not isinstance(last, int):
            raise StudyError(f"{where}: both variants need an integer 'steps'")
        if step > last:
            raise StudyError(f"{where}: '{of}' trains {last} steps, not {step}")
        if step < last and step not in target["train"].get("snapshots", []):
            raise StudyError(f"{where}: '{of}' writes no snapshot at step {step}")
        v["snapshot_of"] = of


def _cross_tasks(study, w):
    """The variants crossed with the study's tasks (validated): "task-variant" for each task, in
    task order, each variant after the other within a task."""
    tasks = study["tasks"]
    if not isinstance(tasks, dict) or not tasks:
        raise StudyError(f"{w}: tasks: expected a non-empty object of name -> settings")
    _names([{"name": t} for t in tasks], f"{w}: tasks")
    out = []
    for t, spec in tasks.items():
        where = f"{w}: tasks.{t}"
        _check_keys(spec, TASK_KEYS, where)
        spec.setdefault("label", t)
        spec.setdefault("dataset", t)
        spec.setdefault("train", {})
        spec.setdefault("sweep", {})
        spec.setdefault("note", "")
        if spec["dataset"] not in study["datasets"]:
            raise StudyError(f"{where}.dataset: no dataset named '{spec['dataset']}'")
        _check_keys(spec["train"], TRAIN_KEYS | DP_TRAIN_KEYS, f"{where}.train")
        if not isinstance(spec["sweep"], dict):
            raise StudyError(f"{where}.sweep: expected an object merged into the sweep")
        for v in study["variants"]:
            if "dataset" in v:
                raise StudyError(f"{w}: variants.{v['name']}.dataset: a study with tasks takes "
                                 "each variant's dataset from its task")
            x = copy.deepcopy(v)
            x["name"] = f"{t}{TASK_SEP}{v['name']}"
            x["variant_label"] = v.get("label", v["name"])
            x["label"] = f"{spec['label']}: {x['variant_label']}"
            x["task_name"], x["base"], x["dataset"] = t, v["name"], spec["dataset"]
            x["train"] = deep_merge(spec["train"], v.get("train", {}))
            x["sweep"] = deep_merge(spec["sweep"], v.get("sweep", {}))
            out.append(x)
    return out


def _expand(study, names):
    """Variant names with each of a study's own variant names (with tasks) replaced by its
    crossed variants, one per task."""
    if "tasks" not in study:
        return list(names)
    crossed = {}
    for v in study["variants"]:
        crossed.setdefault(v.get("base", v["name"]), []).append(v["name"])
    return [x for n in names for x in crossed.get(n, [n])]


def task_groups(study):
    """[(task name, task settings, {base variant: crossed variant})] of a study with tasks, in
    order; [] without."""
    if "tasks" not in study:
        return []
    return [(t, spec, {v["base"]: v["name"] for v in study["variants"] if v["task_name"] == t})
            for t, spec in study["tasks"].items()]


def file_digest(path):
    return hashlib.sha256(resolve(path).read_bytes()).hexdigest()


def tree_digest(folders, suffixes=None):
    """One digest of every file under `folders` (relative to the repository root), in path
    order: what the harness is built from."""
    h = hashlib.sha256()
    for folder in folders:
        base = resolve(folder)
        files = [base] if base.is_file() else sorted(p for p in base.rglob("*") if p.is_file())
        for p in files:
            if suffixes and p.suffix not in suffixes:
                continue
            h.update(str(p.relative_to(ROOT)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def key(*parts):
    """A cache key: the digest of the canonical JSON of `parts`."""
    text = json.dumps(parts, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def dataset_digest(path):
    """The digest of a demonstration file's content: every group's and dataset's name and
    attributes and every dataset's dtype, shape and bytes, in name order. Two recordings of the
    same episodes give the same digest whatever the file's layout on disk (HDF5 writes object
    times and free space that differ), so a checkpoint keyed by it survives a harness edit
    that leaves the demonstrations as they were."""
    import h5py  # only the runner needs it (study files load without)
    import numpy as np

    h = hashlib.sha256()

    def attrs(obj):
        for name in sorted(obj.attrs):
            value = obj.attrs[name]
            h.update(name.encode() + b"\0" + (value.encode() if isinstance(value, str) else
                                              np.asarray(value).tobytes()) + b"\0")

    def visit(name, obj):
        h.update(name.encode() + b"\0")
        attrs(obj)
        if isinstance(obj, h5py.Dataset):
            h.update(f"{obj.dtype.str}{obj.shape}".encode())
            rows = max(1, (64 << 20) // max(1, obj.dtype.itemsize * int(np.prod(obj.shape[1:]))))
            for i in range(0, obj.shape[0] if obj.shape else 1, rows):
                h.update(np.ascontiguousarray(obj[i:i + rows] if obj.shape else obj[()]).tobytes())

    with h5py.File(path, "r") as f:
        attrs(f)
        names = []
        f.visit(names.append)
        for name in sorted(names):
            visit(name, f[name])
    return h.hexdigest()
