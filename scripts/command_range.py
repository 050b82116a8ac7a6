"""How much of its range a policy's command uses over the pay-out, scenario by scenario.

``python scripts/command_range.py --policy models/residual.zip [--scenarios validation] [--first 30]
[--n-beads 100]`` flies the policy on the first ``K`` scenarios of the set and prints, for each, the
mass ratio, drop speed and drag ratio, J, and the mean, smallest and largest action (in [-1, 1]) and
command (the interface's ``command``: a scale on a law, a rate limit [ft/s] or a force [lbf]) over
the control steps before the snatch; then the correlation over the scenarios of the mean action with
the logarithm of each condition. A policy that adapts the brake to the follower moves its action
with the mass ratio; one that flies the same brake everywhere does not.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import tether_env  # noqa: F401  (registers the envs)
from agents.evaluate import evaluation_kwargs, make_policy
from agents.scenarios import scenario_set

CONDITIONS = ("mass_ratio", "drop_speed_fps", "drag_ratio")
"""The scenario conditions printed and correlated with the mean action."""


def main(argv: list[str] | None = None) -> None:
    """Fly and print (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--policy", required=True, help="a trained model's .zip")
    parser.add_argument("--scenarios", default="validation")
    parser.add_argument("--first", type=int, default=30, help="the first K scenarios of the set")
    parser.add_argument("--n-beads", type=int, default=100)
    args = parser.parse_args(argv)
    spec = make_policy(args.policy)
    if spec.policy is None or spec.env_id is None:
        raise ValueError(f"--policy must be a trained model, got {args.policy!r}")
    env = gym.make(spec.env_id, **evaluation_kwargs({**spec.env_kwargs, "n_beads": args.n_beads}))
    interface = env.unwrapped.interface  # type: ignore[attr-defined]
    scenarios = scenario_set(args.scenarios, first=args.first, n_beads=args.n_beads)
    print(f"{args.policy} on the first {len(scenarios)} {args.scenarios} scenarios, over the steps before the snatch")
    print(f"{'i':>3} {'mass ratio':>10} {'v0 [ft/s]':>9} {'drag ratio':>10} {'J':>9} "
          f"{'mean a':>7} {'min a':>7} {'max a':>7} {'mean command':>12} {'min':>9} {'max':>9}")
    mean_actions = []
    for i, scenario in enumerate(scenarios):
        obs, _ = env.reset(options={"scenario": scenario})
        actions = []
        while True:
            action, _ = spec.policy.predict(obs, deterministic=True)
            actions.append(float(np.clip(np.ravel(action), -1.0, 1.0)[0]))
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        metrics = info["metrics"]
        n_before = max(1, int(metrics["snatch_time_s"] / env.unwrapped.control_interval_s))  # type: ignore[attr-defined]
        paying_out = np.array(actions[:n_before])
        commands = [interface.command(np.array([a])) for a in paying_out]
        mean_actions.append(paying_out.mean())
        print(f"{i:3d} {scenario.mass_ratio:10.4f} {scenario.drop_speed_fps:9.0f} {scenario.drag_ratio:10.2f} "
              f"{metrics['objective_J']:9.4g} {paying_out.mean():+7.3f} {paying_out.min():+7.3f} "
              f"{paying_out.max():+7.3f} {np.mean(commands):12.4g} {min(commands):9.4g} {max(commands):9.4g}")
    for name in CONDITIONS:
        values = np.log([getattr(s, name) for s in scenarios])
        correlation = np.corrcoef(values, mean_actions)[0, 1] if len(scenarios) > 1 else float("nan")
        print(f"correlation of the mean action with log {name}: {correlation:+.2f}")


if __name__ == "__main__":
    main()
