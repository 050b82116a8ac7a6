"""The coarse tail of :mod:`tether_env.tail` against the full flight, on randomised scenarios.

``python -m agents.tail_check [--scenarios 500] [--beads 100] [--tail-beads 10] [--json PATH]``
flies each scenario twice through ``TetherReelResidualRandom-v1`` with the neutral action
(the distribution-wide taper), with and without the tail, and reports how far each metric
moved and what each episode cost.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tether_env.env import TetherReelEnv
from tether_env.params import check_range
from tether_env.registration import ENV_KWARGS
from tether_env.simulate import clear_nominal_cache
from tether_env.tail import DEFAULT_TAIL_BEADS, clear_tail_cache

VALIDATION_METRICS = (
    "objective_J", "miss_distance_ft", "t_steady_s", "max_tension_lbf", "max_follower_accel_g",
    "max_tension_flight_lbf", "max_follower_accel_flight_g", "impact_range_ft",
)
"""The metrics :func:`main` compares."""


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m agents.tail_check``: the coarse tail against the full flight on randomised scenarios.

    Flies ``--scenarios`` episodes of ``TetherReelResidualRandom-v1`` (seeds 0, 1, ...; the
    neutral action, so the distribution-wide taper) with and without the tail, and writes,
    per metric, the largest and mean absolute and relative difference, and the wall times.
    """
    parser = argparse.ArgumentParser(prog="python -m agents.tail_check", description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", type=int, default=500, help="episodes, each a new scenario")
    parser.add_argument("--beads", type=int, default=100, help="beads of the flight")
    parser.add_argument("--tail-beads", type=int, default=DEFAULT_TAIL_BEADS, help="beads of the coarse tail")
    parser.add_argument("--json", type=Path, default=None, help="write the report here")
    args = parser.parse_args(argv)
    check_range("scenarios", args.scenarios, 1, 100_000)
    envs = {
        name: TetherReelEnv(**{**ENV_KWARGS["TetherReelResidualRandom-v1"], "n_beads": args.beads, "tail_beads": tail})
        for name, tail in (("full", None), ("tail", args.tail_beads))
    }
    flown: dict[str, list[dict[str, float]]] = {"full": [], "tail": []}
    seconds = {"full": 0.0, "tail": 0.0}
    for seed in range(args.scenarios):
        for name, env in envs.items():
            clear_nominal_cache()
            clear_tail_cache()
            start = time.perf_counter()
            env.reset(seed=seed)
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(env.neutral_action)
                done = terminated or truncated
            seconds[name] += time.perf_counter() - start
            if info["metrics"] is None:
                raise RuntimeError(f"episode {seed} ({name}) ended without metrics (diverged or truncated)")
            flown[name].append(info["metrics"])
    report: dict = {
        "scenarios": args.scenarios, "beads": args.beads, "tail_beads": args.tail_beads,
        "seconds_per_episode": {name: t / args.scenarios for name, t in seconds.items()},
    }
    for key in VALIDATION_METRICS:
        exact = np.array([m[key] for m in flown["full"]])
        approx = np.array([m[key] for m in flown["tail"]])
        diff = np.abs(approx - exact)
        relative = diff / np.maximum(np.abs(exact), 1e-300)
        report[key] = {
            "max_abs": float(diff.max()), "mean_abs": float(diff.mean()),
            "max_relative": float(relative.max()), "mean_relative": float(relative.mean()),
        }
    text = json.dumps(report, indent=2)
    print(text)
    if args.json is not None:
        args.json.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
