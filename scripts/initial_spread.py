"""The spread of a new PPO policy's actions: SB3's Gaussian beside squashed gSDE at several ``log_std_init``.

``python scripts/initial_spread.py [--env ENV] [--log-std-init -1.5] [--sde-log-std-init L ...]``

Under gSDE (``use_sde``) the noise is ``exp(log_std)`` times the policy's last features, so
the same ``log_std_init`` explores more widely than SB3's state-independent Gaussian. This
prints, for a fresh network of each kind (five seeds, ``net_arch`` [64, 64]), the standard
deviation of the action the env receives at a fixed observation over noise draws, averaged
over 200 observations drawn from a standard normal (what ``VecNormalize`` feeds the
network), so that a squashed-gSDE run can start from the same spread as a Gaussian one.
No env is stepped; nothing is trained.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import gymnasium as gym
import numpy as np


def action_spread(env: gym.Env, log_std_init: float, sde: bool, seeds: int = 5, draws: int = 200) -> float:
    """Mean over observations of the std of the action over noise draws, for fresh PPO policies."""
    import torch as th
    from stable_baselines3 import PPO

    kwargs = {"net_arch": [64, 64], "log_std_init": log_std_init, "squash_output": sde}
    observations = th.as_tensor(
        np.random.default_rng(0).standard_normal((200, *np.shape(env.observation_space.sample()))), dtype=th.float32
    )
    spreads = []
    for seed in range(seeds):
        model = PPO("MlpPolicy", env, seed=seed, use_sde=sde, policy_kwargs=kwargs, device="cpu")
        with th.no_grad():
            samples = []
            for _ in range(draws):
                if sde:
                    model.policy.reset_noise(1)  # a new noise matrix, as at each gSDE resample
                samples.append(model.policy.get_distribution(observations).sample())
            action = th.stack(samples)
            if not sde:  # SB3 clips a Gaussian's samples to the box before the env sees them
                action = action.clamp(-1.0, 1.0)
        spreads.append(action.std(0).mean().item())
    return float(np.mean(spreads))


def main(argv: Sequence[str] | None = None) -> int:
    """Print each spread; 0."""
    import tether_env  # noqa: F401  (registers the envs)

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="TetherReelRandom-v1")
    parser.add_argument("--log-std-init", type=float, default=-1.5, help="the Gaussian's (the brake force's default)")
    parser.add_argument("--sde-log-std-init", type=float, nargs="+", default=[-1.5, -2.0, -2.5, -2.6, -3.0])
    args = parser.parse_args(argv)
    env = gym.make(args.env, n_beads=25)
    print(f"Gaussian, log_std_init {args.log_std_init}: spread {action_spread(env, args.log_std_init, False):.3f}")
    for value in args.sde_log_std_init:
        print(f"squashed gSDE, log_std_init {value}: spread {action_spread(env, value, True):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
