"""Training throughput: env steps per second during PPO's ``learn``, with 1 and 2 environments.

Run ``python benchmarks/bench_train.py [--steps N] [--beads B ...] [--json PATH]``. For each
bead count it trains PPO with the default hyperparameters of ``TetherReelResidualRandom-v1``
(``agents/hyperparams/ppo.yml``: the residual on the distribution-wide taper, the log-J
reward, normalised observations) for ``N`` steps after a warm-up rollout, with one env and
with two envs stepped as one batch (:class:`tether_env.sb3.TetherReelVecEnv`), each as
``python train.py`` builds it (:func:`agents.train.experiment`), and reports steps per second of the whole
``learn`` call (rollouts and gradient updates), the way training meets it.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from agents.train import experiment


def throughput(n_envs: int, n_beads: int, steps: int) -> float:
    n_steps = max(64, 1024 // n_envs)
    with tempfile.TemporaryDirectory() as folder:
        manager = experiment("ppo", "TetherReelResidualRandom-v1", log_folder=folder,
                             hyperparams={"n_envs": n_envs, "n_steps": n_steps}, env_kwargs={"n_beads": n_beads})
        model, _ = manager.setup_experiment()
        model.learn(total_timesteps=n_steps * n_envs)  # warm-up: compiled code, first rollout
        t0 = time.perf_counter()
        model.learn(total_timesteps=steps, reset_num_timesteps=False)
        wall = time.perf_counter() - t0
        model.env.close()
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
