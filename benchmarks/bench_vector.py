"""Env steps per second of the batched vector env against Gymnasium's SyncVectorEnv, in one run.

Run ``python benchmarks/bench_vector.py [--ids ID ...] [--beads 25 100] [--envs 1 4 16 64]
[--episodes 2] [--json PATH]``. For each env id (one per brake interface by default), bead
count and number of sub-envs it steps the env with its neutral action (the interface
commands nothing beyond its passive law; ``TetherReelRandom-v1``, the brake force, flies the
paper's LRM as its passive law, so that every episode is a whole deployment) for
``--episodes`` episodes per sub-env on average, first as ``gym.make_vec`` (the batch,
:mod:`tether_env.vector`), then as ``SyncVectorEnv`` of the same envs (one after another,
the single env's speed), and reports env steps per second of each and their ratio. Every
episode flies a new scenario, so its no-brake flight (for the miss distance) is never
cached.
"""

from __future__ import annotations

import argparse
import functools
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from machine import machine

import tether_env  # noqa: F401  (registers the envs)
from tether_env.simulate import clear_nominal_cache

STEPS_PER_EPISODE = 130
"""About how many 0.1 s steps an episode of the passive LRM takes on the randomised scenarios."""


IDS = {"TetherReelRandom-v1": {"passive_law": "lrm"}, "TetherReelRateRandom-v1": {},
       "TetherReelResidualRandom-v1": {}}
"""An env id per brake interface, and its arguments beside the bead count."""


def steps_per_second(vector_env: gym.vector.VectorEnv, n_steps: int, neutral: np.ndarray) -> float:
    """Env steps per second over ``n_steps`` batch steps, after a warm-up episode's worth."""
    no_command = np.tile(np.asarray(neutral, dtype=np.float32), (vector_env.num_envs, 1))
    clear_nominal_cache()  # the other vector env flew the same scenarios
    vector_env.reset(seed=0)
    for _ in range(STEPS_PER_EPISODE):  # compiled code loaded, the first episodes under way
        vector_env.step(no_command)
    t0 = time.perf_counter()
    for _ in range(n_steps):
        vector_env.step(no_command)
    wall = time.perf_counter() - t0
    vector_env.close()
    return n_steps * vector_env.num_envs / wall


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ids", nargs="+", default=list(IDS), help="env ids (default: one per interface)")
    parser.add_argument("--beads", type=int, nargs="+", default=[25, 100], help="bead counts")
    parser.add_argument("--envs", type=int, nargs="+", default=[1, 4, 16, 64], help="numbers of sub-envs")
    parser.add_argument("--episodes", type=float, default=2.0, help="episodes per sub-env measured, on average")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    out: dict = {"machine": machine(), "ids": {}}
    print(f"{'id':>28} {'beads':>5} {'envs':>5} {'batch [steps/s]':>16} {'sync [steps/s]':>15} {'ratio':>6}")
    for env_id in args.ids:
        out["ids"][env_id] = {}
        for n_beads in args.beads:
            rows = {}
            kwargs = {"n_beads": n_beads, **IDS.get(env_id, {})}
            neutral = gym.make(env_id, **kwargs).unwrapped.neutral_action  # type: ignore[attr-defined]
            for n_envs in args.envs:
                n_steps = round(args.episodes * STEPS_PER_EPISODE)
                batch = steps_per_second(gym.make_vec(env_id, num_envs=n_envs, **kwargs), n_steps, neutral)
                sync = steps_per_second(
                    gym.vector.SyncVectorEnv([functools.partial(gym.make, env_id, **kwargs)] * n_envs), n_steps, neutral
                )
                rows[str(n_envs)] = {"batch": batch, "sync": sync, "ratio": batch / sync}
                print(f"{env_id:>28} {n_beads:>5} {n_envs:>5} {batch:>16.0f} {sync:>15.0f} {batch / sync:>6.2f}",
                      flush=True)
            out["ids"][env_id][str(n_beads)] = rows
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
