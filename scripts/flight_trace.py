"""One flight, step by step: what a policy commands and what the line does.

Flies a policy (a trained model, or a fixed law held through the model's interface with
``--held``) on one scenario of a set and prints, every ``--every`` control steps, the time,
the line paid out, the pay-out rate, the command in the interface's units (its
``command``: a rate limit [ft/s], a brake force [lbf] or a scale on a law) and the
tension at the reel, then the peak load and the mean and largest change of the command
between steps. Each row is the state a command was chosen in. Observations are read back
in physical units with the env's own scales (``tether_env.env.SENSOR_SCALES``)::

    python scripts/flight_trace.py --policy logs/.../best_model.zip --scenarios validation --index 4
    python scripts/flight_trace.py --policy taper:distribution --held --env TetherReelRateRandom-v1 --index 4
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np

import tether_env  # noqa: F401  (registers the envs)
from agents.baselines import LawPolicy
from agents.evaluate import evaluation_kwargs, make_policy, scenario_conditions
from agents.scenarios import scenario_set
from tether_env.env import SENSOR_SCALES

COMMAND_LABELS = {"brake_force": "force [lbf]", "rate_setpoint": "limit [ft/s]", "law_scale": "scale [-]"}
"""The command column's heading for each interface (by name)."""


def main(argv: list[str] | None = None) -> None:
    """Fly and print (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--policy", required=True, help="a trained model's .zip or a fixed law (with --held)")
    parser.add_argument("--held", action="store_true", help="fly the fixed law through the env's interface")
    parser.add_argument("--env", help="env id (default: the model's own)")
    parser.add_argument("--scenarios", default="validation")
    parser.add_argument("--index", type=int, default=0, help="which scenario of the set")
    parser.add_argument("--n-beads", type=int, default=100)
    parser.add_argument("--every", type=int, default=5, help="print every N-th control step")
    parser.add_argument("--env-kwargs", type=json.loads, default={},
                        help='env arguments as JSON, over the policy\'s own, e.g. \'{"control_interval_s": 0.005}\'')
    args = parser.parse_args(argv)
    spec = make_policy(args.policy, held=args.held)
    env_id = args.env or spec.env_id
    if env_id is None:
        raise ValueError("--env is needed for a fixed law")
    env = gym.make(env_id, **evaluation_kwargs({**spec.env_kwargs, **args.env_kwargs, "n_beads": args.n_beads}))
    policy = spec.policy if spec.policy is not None else LawPolicy(spec.law, env=env)
    scenario = scenario_set(args.scenarios, n_beads=args.n_beads)[args.index]
    obs, _ = env.reset(options={"scenario": scenario})
    interface = env.unwrapped.interface  # type: ignore[attr-defined]
    commands, step = [], 0
    label = COMMAND_LABELS.get(interface.name, "command")
    print(f"{args.policy} on {args.scenarios}[{args.index}]: {scenario_conditions(scenario)}")
    print(f"{'t [s]':>7} {'paid out [ft]':>14} {'rate [ft/s]':>12} {label:>14} {'reel tension [lbf]':>19}")
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        commands.append(interface.command(np.clip(np.ravel(action), -1.0, 1.0)))
        t, s = obs[5] * SENSOR_SCALES["time"], obs[0] * SENSOR_SCALES["payout"]
        rate, tension = obs[1] * SENSOR_SCALES["payout_rate"], obs[2] * SENSOR_SCALES["reel_tension"]
        if step % args.every == 0:
            print(f"{t:7.2f} {s:14.1f} {rate:12.1f} {commands[-1]:14.1f} {tension:19.0f}")
        obs, _, terminated, truncated, info = env.step(action)
        step += 1
        if terminated or truncated:
            break
    change = np.diff(commands)
    metrics = info.get("metrics")
    print(f"{step} steps; command change per step: mean |d| {np.abs(change).mean():.3g}, "
          f"largest up {change.max():.3g}, down {change.min():.3g}")
    if metrics is None:
        print("no metrics: the flight diverged or ran out of time")
    else:
        print(f"peak load {metrics['max_tension_lbf']:.0f} lbf, snatch at {metrics['snatch_time_s']:.2f} s, "
              f"J {metrics['objective_J']:.4g}")


if __name__ == "__main__":
    main()
