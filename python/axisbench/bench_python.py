"""What axisbench costs from Python (scripts/bench_python.py): axisbench.make's environment
stepped from a Python loop (env steps/s), the vector environment stepping N episodes per call
on C++ threads (env steps/s over all of them), and axisbench.evaluate with a Python policy in
process against `axisbench eval` with the same policy behind scripts/serve_policy.py (episodes
per minute, same sweep, same episodes). The policy is the zero action (the reference server's
`zero`): what is measured is the harness and the path to the policy, not a model. Each figure
is the median of --repeats timed runs after one untimed warm-up; run it on an idle machine.

Prints a table, and with --json writes the figures (their names carry the unit) and the
settings."""

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from axisbench.paths import BINARY, ROOT

TASK = "pick_up_bowl"
SWEEP = ROOT / "tasks/sweeps/pick_up_bowl_4x4.json"


def zero_policy(obs):
    return np.zeros(7, np.float32)


def _median_rate(fn, count, repeats):
    """count / seconds of fn(), median over `repeats` runs after one warm-up run."""
    fn()
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        rates.append(count / (time.perf_counter() - t0))
    return statistics.median(rates)


def env_steps_per_s(args):
    import axisbench
    env = axisbench.make(TASK, image_size=args.image_size, max_episode_steps=args.steps + 1)
    action = np.zeros(7, np.float32)

    def run():
        env.reset(seed=0)
        for _ in range(args.steps):
            env.step(action)
    return _median_rate(run, args.steps, args.repeats)


def vector_env_steps_per_s(args):
    import axisbench
    vec = axisbench.make_vec(TASK, args.envs, threads=args.threads, image_size=args.image_size,
                             max_episode_steps=args.steps + 1)
    actions = np.zeros((args.envs, 7), np.float32)

    def run():
        vec.reset(seed=0)
        for _ in range(args.steps):
            vec.step(actions)
    return _median_rate(run, args.steps * args.envs, args.repeats)


def _sweep_file(args, d):
    """The sweep with the benchmark's step limit (every episode runs its full length)."""
    sweep = json.loads(SWEEP.read_text())
    sweep["max_steps"] = args.episode_steps
    path = pathlib.Path(d) / "sweep.json"
    path.write_text(json.dumps(sweep))
    return path


def evaluate_episodes_per_min(args):
    import axisbench
    with tempfile.TemporaryDirectory() as d:
        sweep = _sweep_file(args, d)
        runs = iter(range(10**6))

        def run():
            axisbench.evaluate(zero_policy, task=ROOT / f"tasks/{TASK}.json", sweep=sweep,
                               out=pathlib.Path(d) / f"run{next(runs)}", limit=args.episodes)
        return 60 * _median_rate(run, args.episodes, args.repeats)


def socket_eval_episodes_per_min(args):
    from axisbench.serve.launch import ReferenceServer
    with tempfile.TemporaryDirectory() as d, ReferenceServer(["--policy", "zero"]) as server:
        sweep = _sweep_file(args, d)
        runs = iter(range(10**6))

        def run():
            p = subprocess.run([str(BINARY), "eval", "--task", str(ROOT / f"tasks/{TASK}.json"),
                                "--sweep", str(sweep), "--policy", server.url, "--out",
                                str(pathlib.Path(d) / f"run{next(runs)}"), "--limit",
                                str(args.episodes), "--quiet"], capture_output=True, text=True)
            if p.returncode != 0:
                raise SystemExit(f"bench_python: axisbench eval failed: {p.stderr.strip()}")
        return 60 * _median_rate(run, args.episodes, args.repeats)


def run(args):
    result = {
        "env_steps_per_s": env_steps_per_s(args),
        "vector_env_steps_per_s": vector_env_steps_per_s(args),
        "evaluate_episodes_per_min": evaluate_episodes_per_min(args),
        "socket_eval_episodes_per_min": socket_eval_episodes_per_min(args),
        "settings": {"task": TASK, "image_size": args.image_size, "steps": args.steps,
                     "envs": args.envs, "threads": args.threads, "episodes": args.episodes,
                     "episode_steps": args.episode_steps, "repeats": args.repeats,
                     "views": ["front", "wrist"], "cues": ["axis_cue"], "policy": "zero"},
    }
    return result


def print_result(r):
    s = r["settings"]
    print(f"Python env           {r['env_steps_per_s']:8.1f} steps/s   ({s['image_size']} px, "
          f"front + wrist + axis_cue)")
    print(f"vector env           {r['vector_env_steps_per_s']:8.1f} steps/s   ({s['envs']} envs, "
          f"{s['threads']} threads)")
    print(f"evaluate (in proc.)  {r['evaluate_episodes_per_min']:8.1f} episodes/min "
          f"({s['episodes']} episodes of {s['episode_steps']} steps, zero policy)")
    print(f"eval via the socket  {r['socket_eval_episodes_per_min']:8.1f} episodes/min "
          f"(the same, serve_policy.py --policy zero)")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--image-size", type=int, default=256, help="both views' size, pixels")
    p.add_argument("--steps", type=int, default=200, help="env steps per timed run")
    p.add_argument("--envs", type=int, default=4, help="vector env: environments")
    p.add_argument("--threads", type=int, default=2, help="vector env: C++ threads")
    p.add_argument("--episodes", type=int, default=8, help="evaluate: episodes per timed run")
    p.add_argument("--episode-steps", type=int, default=50, help="evaluate: steps per episode")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--json", help="also write the figures here")
    args = p.parse_args(argv)
    if min(args.image_size, args.steps, args.envs, args.threads, args.episodes,
           args.episode_steps, args.repeats) < 1:
        p.error("every count must be positive")
    result = run(args)
    print_result(result)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
