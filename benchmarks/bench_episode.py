"""Where an episode's time goes: the steps before the reel locks, the flight after it, the no-brake flight.

Run ``python benchmarks/bench_episode.py [--env TetherReelResidualRandom-v1] [--beads 25 100]
[--episodes 8] [--json PATH]``. For each bead count it flies ``--episodes`` episodes of the
env with the neutral action (each a new scenario, seeds 0, 1, ...), in one process, and
reports the mean seconds of each part of an episode, timed around the env's own three
parts of a step (``begin_step``, the physics, ``end_step``):

- the physics of the control steps up to the reel's lock;
- the physics of the rest of the flight, from the lock to ground impact;
- the no-brake flight of the scenario, for the miss distance (the nominal impact point);
- everything else: the interface, the observation, the infos, the metrics.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
from machine import machine

import tether_env  # registers the envs
from tether_env import physics as dyn
from tether_env.simulate import clear_nominal_cache, nominal_impact_ft


def episode_parts(env: tether_env.TetherReelEnv, seed: int) -> dict[str, float]:
    """Seconds of each part of one episode (see the module docstring)."""
    clear_nominal_cache()
    start = time.perf_counter()
    env.reset(seed=seed)
    parts = {"before_lock_s": 0.0, "after_lock_s": 0.0, "nominal_s": 0.0}
    done = False
    while not done:
        duration = env.begin_step(env.neutral_action)
        sim = env.deployment
        t0 = time.perf_counter()
        status = sim.advance(duration, stop_at_lock=True)
        parts["before_lock_s"] += time.perf_counter() - t0
        if status == dyn.STATUS_LOCKED:
            t0 = time.perf_counter()
            sim.advance(env.flight_time_left_s)
            parts["after_lock_s"] += time.perf_counter() - t0
        if sim.impacted:
            t0 = time.perf_counter()
            nominal_impact_ft(env.scenario)
            parts["nominal_s"] += time.perf_counter() - t0
        _, _, terminated, truncated, _ = env.end_step(False)
        done = terminated or truncated
    parts["other_s"] = time.perf_counter() - start - sum(parts.values())
    return parts


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="TetherReelResidualRandom-v1", help="registered env id")
    parser.add_argument("--beads", type=int, nargs="+", default=[25, 100], help="bead counts")
    parser.add_argument("--episodes", type=int, default=8, help="episodes per bead count")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    out: dict = {"machine": machine(), "env": args.env, "episodes": args.episodes, "beads": {}}
    print(f"{'beads':>5} {'before lock [s]':>16} {'after lock [s]':>15} {'no-brake [s]':>13} {'other [s]':>10}")
    for n_beads in args.beads:
        env = gym.make(args.env, n_beads=n_beads).unwrapped
        episode_parts(env, 10_000)  # compiled code loaded
        runs = [episode_parts(env, seed) for seed in range(args.episodes)]
        mean = {key: sum(r[key] for r in runs) / len(runs) for key in runs[0]}
        out["beads"][str(n_beads)] = mean
        print(f"{n_beads:>5} {mean['before_lock_s']:>16.3f} {mean['after_lock_s']:>15.3f} "
              f"{mean['nominal_s']:>13.3f} {mean['other_s']:>10.3f}", flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
