"""How much exploration noise a brake interface tolerates: a fixed law flown with noisy actions.

``python scripts/action_noise.py [--env ID] [--law SPEC] [--sigmas S ...] [--first K]
[--n-beads N] [--control-interval-s T] [--json PATH]`` flies the law (default the distribution-wide taper) held
through the env's interface (default the rate set-point, ``TetherReelRate-v1``) on the
first ``K`` validation scenarios, with independent Gaussian noise of each spread ``S`` added
to every action before it is clipped to [-1, 1], as a PPO policy's Gaussian exploration
does, and prints the mean, median and worst J of each spread. The spread that a good
policy's actions survive bounds the initial ``log_std_init`` worth searching
(:mod:`agents.samplers`).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import tether_env  # noqa: F401  (registers the ids)
from agents.baselines import LawPolicy
from agents.evaluate import evaluate
from tether_env.design import law_from_spec


class NoisyPolicy:
    """A policy's actions plus Gaussian noise of spread ``sigma``, clipped to [-1, 1] (seeded)."""

    def __init__(self, policy: Any, sigma: float, seed: int = 0) -> None:
        self.policy, self.sigma = policy, float(sigma)
        self.rng = np.random.default_rng(seed)
        self.name = f"{policy.name}+noise({sigma:g})"

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """SB3's ``predict``: the wrapped policy's action plus noise."""
        action, state = self.policy.predict(observation, state, episode_start, deterministic)
        noisy = action + self.sigma * self.rng.standard_normal(np.shape(action))
        return np.clip(noisy, -1.0, 1.0).astype(np.float32), state


def main(argv: list[str] | None = None) -> int:
    """Fly the law at each noise spread (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="TetherReelRate-v1", help="env id whose interface flies the law")
    parser.add_argument("--law", default="taper:distribution", help="fixed law (agents.evaluate's names)")
    parser.add_argument("--sigmas", type=float, nargs="+", default=[0.0, 0.005, 0.02, 0.05, 0.2])
    parser.add_argument("--first", type=int, default=20, help="validation scenarios (default 20)")
    parser.add_argument("--n-beads", type=int, default=25, help="tether beads (default 25)")
    parser.add_argument("--control-interval-s", type=float, default=None, help="the env's (default its own)")
    parser.add_argument("--json", type=Path, default=None, help="write the summaries here")
    args = parser.parse_args(argv)
    if any(not (math.isfinite(s) and s >= 0.0) for s in args.sigmas):
        raise SystemExit("--sigmas must be finite and non-negative")
    kwargs: dict[str, Any] = {"n_beads": args.n_beads}
    if args.control_interval_s is not None:
        kwargs["control_interval_s"] = args.control_interval_s
    env = gym.make(args.env, **kwargs)
    law = LawPolicy(law_from_spec(args.law), env=env)
    env.close()
    rows = []
    for sigma in args.sigmas:
        out = evaluate(NoisyPolicy(law, sigma), "validation", first=args.first, env_id=args.env,
                       env_kwargs=kwargs)
        j = out["summary"]["objective_J"]
        rows.append({"sigma": sigma, "log_sigma": math.log(sigma) if sigma > 0 else None,
                     **{k: j[k] for k in ("mean", "median", "worst")}})
        print(f"sigma {sigma:g}: mean J {j['mean']:.3g}, median {j['median']:.3g}, worst {j['worst']:.3g}", flush=True)
    if args.json is not None:
        command = "python scripts/action_noise.py " + " ".join(
            [f"--env {args.env}", f"--law {args.law}", "--sigmas", *map(str, args.sigmas),
             f"--first {args.first}", f"--n-beads {args.n_beads}",
             *([f"--control-interval-s {args.control_interval_s}"] if args.control_interval_s else []),
             f"--json {args.json}"])
        args.json.write_text(json.dumps({"command": command, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
