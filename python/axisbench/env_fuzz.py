"""A fuzz of axisbench.make's step/reset arguments (scripts/fuzz_python_env.py; the CI test runs
a fixed number of iterations): random calls of reset (seeds and options of any type, known keys
with bad values) and step (actions of wrong shapes, types, NaN, infinities, huge values), and
render. Every call either works or raises ValueError, TypeError or RuntimeError naming the
problem; anything else is a failure, and a crash of the interpreter ends the run."""

import argparse
import json
import sys

import numpy as np

REFUSALS = (ValueError, TypeError, RuntimeError)
TASK = "pick_up_bowl"


def _junk(rng):
    """A value of a random kind."""
    kinds = [lambda: None, lambda: int(rng.integers(-10**6, 10**6)),
             lambda: float(rng.choice([np.nan, np.inf, -np.inf, 1e300, -0.0, 0.5])),
             lambda: "x" * int(rng.integers(0, 5)), lambda: [], lambda: {}, lambda: b"\x00",
             lambda: np.zeros(int(rng.integers(0, 9))), lambda: object(), lambda: True,
             lambda: 2**64, lambda: -1]
    return kinds[int(rng.integers(len(kinds)))]()


def _action(rng):
    kind = int(rng.integers(8))
    if kind == 0:
        return rng.normal(0, 0.02, 7)
    if kind == 1:
        return np.r_[rng.normal(0, 0.02, 6), rng.choice([-1.0, 1.0])].astype(np.float32)
    if kind == 2:
        a = rng.normal(0, 1, 7)
        a[int(rng.integers(7))] = rng.choice([np.nan, np.inf, -np.inf])
        return a
    if kind == 3:
        return rng.normal(0, 0.02, tuple(int(x) for x in rng.integers(0, 9, int(rng.integers(0, 3)))))
    if kind == 4:
        return rng.normal(0, 10.0 ** rng.integers(0, 7), 7)  # huge but finite: executed
    if kind == 5:
        return list(rng.normal(0, 0.02, 7))
    if kind == 6:
        return rng.integers(-2, 2, 7)
    return _junk(rng)


def _options(rng):
    kind = int(rng.integers(7))
    if kind == 0:
        return None
    if kind == 1:
        return {"index": _junk(rng)}
    if kind == 2:
        return {"placement": {"objects": [{"name": "bowl", "xy": [float(rng.uniform(0.2, 0.8)),
                                                                 float(rng.uniform(-0.4, 0.4))],
                                           "yaw": _junk(rng)}]}}
    if kind == 3:
        return {"calibration": {"rotation_deg": _junk(rng)}}
    if kind == 4:
        return {"azimuth_offset_deg": _junk(rng)}
    if kind == 5:
        return {"episode": _junk(rng)}
    return _junk(rng)


def fuzz(iterations, seed=0, image_size=48, task=TASK):
    """Runs `iterations` random calls; returns the counts (calls, accepted, refused, crashes:
    exceptions of another type, which are re-raised at the end with the first's call)."""
    import axisbench
    rng = np.random.default_rng(seed)
    env = axisbench.make(task, views=("front",), image_size=image_size, max_episode_steps=20)
    counts = {"calls": 0, "accepted": 0, "refused": 0, "crashes": 0}
    first = None
    for _ in range(iterations):
        what = int(rng.integers(10))
        if what < 2:
            call = ("reset", rng.choice([None, 0, int(rng.integers(0, 2**63))], p=[.2, .2, .6])
                    if rng.random() < 0.8 else _junk(rng), _options(rng))
        elif what < 9:
            call = ("step", _action(rng))
        else:
            call = ("render",)
        counts["calls"] += 1
        try:
            if call[0] == "reset":
                env.reset(seed=call[1], options=call[2])
            elif call[0] == "step":
                env.step(call[1])
            else:
                env.render()
            counts["accepted"] += 1
        except REFUSALS:
            counts["refused"] += 1
        except Exception as e:  # noqa: BLE001 (what the fuzz looks for)
            counts["crashes"] += 1
            first = first or (repr(call)[:300], e)
    env.close()
    if first:
        raise AssertionError(f"{counts['crashes']} calls raised another exception; first: "
                             f"{first[0]}: {type(first[1]).__name__}: {first[1]}")
    return counts


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--iterations", type=int, default=1000, help="calls per round")
    p.add_argument("--seed", type=int, default=0, help="of the first round (then +1 a round)")
    p.add_argument("--seconds", type=float, default=0.0,
                   help="run rounds until this much time has passed (0: one round)")
    a = p.parse_args(argv)
    import time
    start, seed = time.monotonic(), a.seed
    total = {"rounds": 0, "calls": 0, "accepted": 0, "refused": 0, "crashes": 0}
    while True:
        counts = fuzz(a.iterations, seed)
        total["rounds"] += 1
        for k, v in counts.items():
            total[k] += v
        seed += 1
        if time.monotonic() - start >= a.seconds:
            break
    print(json.dumps(total))
    return 0


if __name__ == "__main__":
    sys.exit(main())
