"""Training throughput: env steps per second during PPO's ``learn``, with 1 and 2 environments.

Run ``python benchmarks/bench_train.py [--steps N] [--beads B ...] [--json PATH]``. For each
bead count it trains PPO with the default hyperparameters of ``TetherReelResidualRandom-v1``
(``agents/hyperparams/ppo.yml``: the residual on the distribution-wide taper, the log-J
reward, normalised observations) for ``N`` steps after a warm-up rollout, with one env and
with two envs stepped as one batch (``train.py``'s ``make_vec_env``,
:class:`tether_env.sb3.TetherReelVecEnv`), and reports steps per second of the whole
``learn`` call (rollouts and gradient updates), the way training meets it.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import tether_env  # noqa: F401  (registers the envs)
from agents.train import algorithm_kwargs, load_hyperparams, make_vec_env


def throughput(n_envs: int, n_beads: int, steps: int) -> float:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    params = load_hyperparams("ppo", "TetherReelResidualRandom-v1", {})
    env_kwargs = dict(params["env_kwargs"], n_beads=n_beads)
    venv = VecNormalize(make_vec_env("TetherReelResidualRandom-v1", env_kwargs, params["env_wrapper"], n_envs, 0),
                        norm_reward=False)
    kwargs = algorithm_kwargs(params)
    kwargs["n_steps"] = max(64, 1024 // n_envs)
    model = PPO(params["policy"], venv, seed=0, device="cpu", **kwargs)
    model.learn(total_timesteps=kwargs["n_steps"] * n_envs)  # warm-up: compiled code, first rollout
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t0
    venv.close()
    return steps / wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=8192, help="training steps per measurement")
    parser.add_argument("--beads", type=int, nargs="+", default=[25, 100], help="bead counts to measure")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    out = {}
    print(f"{'beads':>6} {'1 env [steps/s]':>16} {'2 envs [steps/s]':>17}")
    for n in args.beads:
        one, two = throughput(1, n, args.steps), throughput(2, n, args.steps)
        out[str(n)] = {"one_env": one, "two_envs": two}
        print(f"{n:>6} {one:>16.0f} {two:>17.0f}", flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
