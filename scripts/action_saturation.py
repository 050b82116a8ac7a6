"""How often a trained policy's mean action sits at or past the end of the action box.

``python scripts/action_saturation.py MODEL [MODEL ...] [--first 3]``

SB3's PPO draws each action from a Gaussian whose mean is unbounded and clips the sample to
the box. Once the mean is past an end by a few standard deviations, every sample gives the
same action and PPO's update has nothing to pull the mean back with. This flies each model
(deterministic, as every evaluation does) on the first ``--first`` validation scenarios at
its evaluation bead count and prints, per scenario, the share of steps at which the mean
action is above 1 and below -1 (a Gaussian's), the shares at which it is within 0.01 and
0.1 of either end (a squashed policy's mean, ``tanh`` of the Gaussian's, is never past it), and
the Gaussian's standard deviation (before the tanh, for a squashed policy). Validation
only. Written here because neither SB3 nor the RL Zoo reports where a policy's mean lies
against its bounds.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np


def mean_actions(model_path: str, first: int) -> list[tuple[np.ndarray, float]]:
    """Per scenario: the policy's mean action at each step (the env's units, [-1, 1] inside the box) and its spread."""
    import gymnasium as gym
    import torch as th

    from agents.evaluate import make_policy
    from agents.scenarios import scenario_set
    from agents.trained import load_trained

    spec = make_policy(model_path)  # the env and arguments every evaluation flies it in
    if spec.env_id is None:
        raise ValueError(f"model must be a trained model (.zip), got {model_path!r}")
    policy, _ = load_trained(model_path)
    env = gym.make(spec.env_id, **spec.env_kwargs)
    squashed = bool(getattr(policy.model.policy, "squash_output", False))
    flights = []
    for scenario in scenario_set("validation", first=first):
        observation, _ = env.reset(options={"scenario": scenario})
        means, spread, done = [], 0.0, False
        while not done:
            with th.no_grad():
                inputs = th.as_tensor(policy.normalize(observation[None]), dtype=th.float32)
                distribution = policy.model.policy.get_distribution(inputs).distribution
                mean = distribution.mean.numpy()[0, 0]
                spread = float(distribution.stddev.numpy().ravel()[0])
            means.append(np.tanh(mean) if squashed else mean)
            action, _ = policy.predict(observation, deterministic=True)
            observation, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        flights.append((np.asarray(means), spread))
    return flights


def main(argv: Sequence[str] | None = None) -> int:
    """Print each model's shares; 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="+")
    parser.add_argument("--first", type=int, default=3, help="validation scenarios to fly (default 3)")
    args = parser.parse_args(argv)
    for path in args.models:
        print(path)
        for k, (means, spread) in enumerate(mean_actions(path, args.first), start=1):
            print(
                f"  scenario {k}: {means.size} steps, mean above 1 at {np.mean(means > 1):.0%},"
                f" below -1 at {np.mean(means < -1):.0%},"
                f" within 0.01 of an end at {np.mean(np.abs(means) >= 0.99):.0%},"
                f" within 0.1 at {np.mean(np.abs(means) >= 0.9):.0%};"
                f" spread {spread:.3f}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
