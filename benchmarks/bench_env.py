"""Speed of the Gymnasium env: whole episodes and env steps per second.

Run ``python benchmarks/bench_env.py [--json PATH] [--repeats R] [--steps N]``. It measures

1. one whole episode of ``TetherReel-v1`` at 25, 50, 100 and 200 beads, in one process
   pinned to one core, with the paper's LRM as the passive law and no command (the
   episode ends at the reel's lock, then the rest of the flight is integrated in that
   step): best of ``R`` episodes, the no-brake impact point (for the miss distance)
   already cached, as it is when one scenario is flown again; and the same with that
   cache cleared, as for every new scenario of ``TetherReelRandom-v1``;
2. env steps per second at the default control interval (0.1 s) on ``TetherReelRandom-v1``
   at 100 beads, a new scenario every episode as in training, with the paper's LRM as the
   passive law and no command (so that every episode is a whole deployment, whatever the
   draw): one env on one core, and a vector of two (Gymnasium's ``AsyncVectorEnv``, one
   process per env) on two cores.

Targets (issue 3): one whole episode under 1 s at 100 beads and under 0.1 s at 25 beads.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from machine import machine

import tether_env  # noqa: F401  (registers the envs)
from tether_env.simulate import clear_nominal_cache

BEADS = (25, 50, 100, 200)


def pin(cores: set[int]) -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, cores)


def episode_wall_s(n_beads: int, repeats: int, cached: bool) -> tuple[float, int]:
    env = gym.make("TetherReel-v1", n_beads=n_beads, passive_law="lrm")
    action = np.array([-1.0], dtype=np.float32)
    best, steps = float("inf"), 0
    for i in range(repeats + 1):
        if not cached:
            clear_nominal_cache()
        t0 = time.perf_counter()
        env.reset(seed=i)
        n = 0
        while True:
            _, _, terminated, truncated, _ = env.step(action)
            n += 1
            if terminated or truncated:
                break
        wall = time.perf_counter() - t0
        if i > 0:  # the first episode compiles or loads the compiled code
            best, steps = min(best, wall), n
    env.close()
    return best, steps


def steps_per_second(n_envs: int, n_steps: int) -> float:
    no_command = np.array([-1.0], dtype=np.float32)
    if n_envs == 1:
        env = gym.make("TetherReelRandom-v1", passive_law="lrm")
        env.reset(seed=0)
        for _ in range(20):  # warm up
            _, _, term, trunc, _ = env.step(no_command)
            if term or trunc:
                env.reset()
        t0 = time.perf_counter()
        for _ in range(n_steps):
            _, _, term, trunc, _ = env.step(no_command)
            if term or trunc:
                env.reset()
        wall = time.perf_counter() - t0
        env.close()
        return n_steps / wall
    venv = gym.make_vec("TetherReelRandom-v1", num_envs=n_envs, vectorization_mode="async", passive_law="lrm")
    actions = np.full((n_envs, 1), -1.0, dtype=np.float32)
    venv.reset(seed=0)
    for _ in range(20):
        venv.step(actions)
    t0 = time.perf_counter()
    for _ in range(n_steps // n_envs):
        venv.step(actions)
    wall = time.perf_counter() - t0
    venv.close()
    return (n_steps // n_envs) * n_envs / wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    parser.add_argument("--repeats", type=int, default=5, help="episodes per bead count (best is reported)")
    parser.add_argument("--steps", type=int, default=3000, help="env steps per steps-per-second measurement")
    args = parser.parse_args()
    allowed = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else [0]
    out: dict[str, object] = {"machine": machine(), "cores": len(allowed)}
    # the vector first, before this process is pinned: its workers would inherit the pin
    two = steps_per_second(2, args.steps) if len(allowed) >= 2 else float("nan")
    pin({allowed[-1]})
    print(f"{'beads':>6} {'steps':>6} {'episode [s]':>12} {'new scenario [s]':>17}")
    episodes = {}
    for n in BEADS:
        wall, steps = episode_wall_s(n, args.repeats, cached=True)
        fresh, _ = episode_wall_s(n, max(1, args.repeats // 2), cached=False)
        episodes[n] = {"steps": steps, "episode_s": wall, "episode_new_scenario_s": fresh}
        print(f"{n:>6} {steps:>6} {wall:>12.3f} {fresh:>17.3f}")
    out["episodes"] = episodes
    one = steps_per_second(1, args.steps)
    print(f"TetherReelRandom-v1, passive LRM, 100 beads: {one:.0f} steps/s (one env, one core)")
    print(f"TetherReelRandom-v1, passive LRM, 100 beads: {two:.0f} steps/s (AsyncVectorEnv of two)")
    out["steps_per_s"] = {"one_env": one, "async_vector_of_two": two}
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
