"""How sharp the design point's optimum is, in the default agent's action space.

``python scripts/design_point_headroom.py [--json PATH] [--evaluations N]`` flies the
design point at 100 beads in the env's ``"taper_spring"`` mode (the distribution-wide
taper with the design-point LLM's spring, ``taper_range`` 8) and reports:

- J of a few constant actions: the taper alone (spring released) at several strengths, and
  the spring alone (spring engaged, taper loosened 8-fold), which is the LLM designed there;
- the best open-loop schedule of the taper alone found by Nelder-Mead: ``a[0]`` a
  piecewise-linear function of the line paid out (knots at :data:`KNOTS` ft), ``a[1] = -1``;
- J when that schedule's knots are moved by Gaussian noise of 0.01 and 0.03 (seeded):
  how far a policy that is almost the optimum lands from it.

J's time to steady state is the last time the relative acceleration exceeds 0.5 g, a
discontinuous function of the actions, so its optimum at one scenario is a set of edges.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from scipy.optimize import minimize

import tether_env  # noqa: F401  (registers the envs)
from tether_env.params import Scenario

KNOTS = (0.0, 300.0, 500.0, 700.0, 850.0, 950.0, 1000.0)
"""Pay-out [ft] of the schedule's knots."""
START = (0.05, 0.45, 0.6, 0.68, 0.69, 0.5, 0.28)
"""The schedule's starting knots (about the shape the trained agent flies there)."""
ENV_KWARGS = {"n_beads": 100, "action": "taper_spring", "passive_law": "taper:distribution+llm:design_point",
              "taper_range": 8.0}


def fly(env: gym.Env, schedule: np.ndarray | None, constant: tuple[float, float] | None = None) -> float:
    """J of one design-point episode under a pay-out schedule of ``a[0]`` (spring released) or a constant action."""
    base = env.unwrapped
    obs, _ = env.reset(options={"scenario": Scenario()})
    total = 0.0
    while True:
        if constant is not None:
            action = constant
        else:
            assert schedule is not None
            action = (float(np.clip(np.interp(obs[0] * 1000.0, KNOTS, schedule), -1.0, 1.0)), -1.0)
        obs, reward, terminated, truncated, _ = env.step(np.array(action, dtype=np.float32))
        total += float(reward)
        if terminated or truncated:
            return float(base.initial_objective - total)  # type: ignore[attr-defined]


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    parser.add_argument("--evaluations", type=int, default=800, help="episodes of the Nelder-Mead search")
    args = parser.parse_args()
    t0 = time.perf_counter()
    env = gym.make("TetherReel-v0", **ENV_KWARGS)
    constants = {f"taper alone, a0 = {a0:+.2f}": fly(env, None, (a0, -1.0)) for a0 in (-0.5, 0.0, 0.5, 1.0)}
    constants["spring alone (a0 = +1, spring engaged)"] = fly(env, None, (1.0, 1.0))
    start = np.array(START)
    simplex = np.vstack([start, start + 0.1 * np.eye(len(START))])
    result = minimize(lambda x: fly(env, x), start, method="Nelder-Mead",
                      options={"maxfev": args.evaluations, "initial_simplex": simplex, "fatol": 1e-6})
    rng = np.random.default_rng(0)
    perturbed = {str(eps): [fly(env, result.x + eps * rng.standard_normal(len(START))) for _ in range(8)]
                 for eps in (0.01, 0.03)}
    out = {
        "command": "python scripts/design_point_headroom.py",
        "env_kwargs": ENV_KWARGS,
        "constant_actions_J": constants,
        "schedule_knots_ft": list(KNOTS),
        "schedule_start": list(START),
        "schedule_best": [float(v) for v in result.x],
        "schedule_best_J": float(result.fun),
        "nelder_mead_evaluations": int(result.nfev),
        "perturbed_J": perturbed,
        "wall_time_s": round(time.perf_counter() - t0, 1),
    }
    for name, value in constants.items():
        print(f"{name:<42} J = {value:.4f}")
    print(f"best taper schedule ({result.nfev} episodes): J = {result.fun:.4f}, knots {np.round(result.x, 3)}")
    for eps, values in perturbed.items():
        print(f"knots moved by {eps}: J {min(values):.4f} to {max(values):.4f} (mean {np.mean(values):.4f})")
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
