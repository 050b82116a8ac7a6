"""One evaluation loop for every policy, fixed law or trained model.

``python -m agents.evaluate --policy POLICY [--env ID] [--episodes N] [--seed S] [--json PATH]``

POLICY is ``none``, ``llm``, ``lrm`` or ``taper`` (default parameters: the paper's for LLM
and LRM), ``llm:NAME``, ``lrm:NAME`` or ``taper:NAME`` (a saved design, such as
``llm:distribution``; names in :mod:`tether_env.design`), or the path of a trained model
(``.zip``). A fixed law is flown as a policy at the control rate (:mod:`agents.baselines`);
with ``--passive`` it is flown as the env's passive law at the physics rate with no
command, exactly as :func:`tether_env.simulate` flies it.

Episode ``i`` starts with ``reset(seed=S + i)``, so every policy meets the same scenarios.
The printout gives the mean, standard deviation, 90th percentile, median and worst of J
and of each metric; the JSON holds, under ``"episodes"``, each episode's scenario and
``"metrics"`` (the simulator's keys), and a ``"summary"``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

import tether_env  # noqa: F401  (registers the envs)
from tether_env.design import law_from_spec
from tether_env.env import DIVERGED_J
from tether_env.params import Scenario

from .baselines import LawPolicy, NoCommandPolicy

SUMMARY_KEYS = (
    "objective_J",
    "J_accel",
    "J_steady",
    "J_load",
    "J_miss",
    "max_tension_lbf",
    "max_follower_accel_g",
    "t_steady_s",
    "miss_distance_ft",
    "snatch_time_s",
    "deployed",
)
"""Metrics summarised by :func:`summarize` (every metric is kept per episode)."""


class Policy(Protocol):
    """Anything that acts: SB3's ``predict`` signature."""

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """The action for an observation, and the next recurrent state."""
        ...


def scenario_conditions(scenario: Scenario) -> dict[str, float]:
    """The four off-design conditions of a scenario (JSON-ready)."""
    return {
        "drop_speed_fps": scenario.drop_speed_fps,
        "mass_ratio": scenario.mass_ratio,
        "drag_ratio": scenario.drag_ratio,
        "tether_stiffness_lbf": scenario.tether_stiffness_lbf,
        "n_beads": scenario.n_beads,
    }


def run_episode(
    env: gym.Env, policy: Policy, *, seed: int | None = None, scenario: Scenario | None = None
) -> dict[str, Any]:
    """One episode; returns the scenario, the metrics (the simulator's keys), the return and the step count."""
    obs, _ = env.reset(seed=seed, options={"scenario": scenario} if scenario is not None else None)
    state: Any = None
    episode_start = np.ones((1,), dtype=bool)
    total, steps = 0.0, 0
    info: dict[str, Any] = {}
    while True:
        action, state = policy.predict(obs, state=state, episode_start=episode_start, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        episode_start = np.zeros((1,), dtype=bool)
        total += float(reward)
        steps += 1
        if terminated or truncated:
            break
    base = env.unwrapped
    return {
        "scenario": scenario_conditions(base.scenario),  # type: ignore[attr-defined]
        "metrics": info.get("metrics"),
        "diverged": bool(info.get("diverged", False)),
        "truncated": bool(truncated),
        "return": total,
        "steps": steps,
    }


def episode_J(episode: dict[str, Any]) -> float:
    """An episode's J, :data:`~tether_env.env.DIVERGED_J` if it has no metrics (diverged or truncated)."""
    metrics = episode["metrics"]
    return float(metrics["objective_J"]) if metrics is not None else DIVERGED_J


def summarize(episodes: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Mean, standard deviation, 90th percentile, median and worst of J and each metric over finished episodes."""
    finished = [e["metrics"] for e in episodes if e["metrics"] is not None]
    out: dict[str, Any] = {
        "episodes": len(episodes),
        "diverged": sum(e["diverged"] for e in episodes),
        "truncated": sum(e["truncated"] for e in episodes),
    }
    for key in SUMMARY_KEYS:
        values = np.array([m[key] for m in finished], dtype=float)
        if values.size == 0:
            continue
        out[key] = {
            "mean": float(values.mean()),
            "std": float(values.std()),
            "p90": float(np.percentile(values, 90)),
            "median": float(np.median(values)),
            "worst": float(values.max()) if key != "deployed" else float(values.min()),
        }
    return out


def make_policy(
    spec: str | Policy, env: gym.Env | None = None, *, passive: bool = False
) -> tuple[Policy, dict[str, Any]]:
    """A policy from a specification (see the module docstring) and the env arguments it needs.

    A fixed law takes its action scaling from ``env`` (the defaults without one). Returns
    the policy and extra env keyword arguments (``passive_law`` with ``passive``, the saved
    env arguments of a trained model).
    """
    if not isinstance(spec, str):
        return spec, {}
    if spec.endswith(".zip") or Path(spec).suffix == ".zip":
        if passive:
            raise ValueError("--passive applies to fixed laws, not to a trained model")
        from .trained import load_trained

        return load_trained(spec)
    law = law_from_spec(spec)
    if passive:
        return NoCommandPolicy(env), {"passive_law": law}
    return LawPolicy(law, env=env), {}


def evaluate(
    policy: str | Policy,
    env_id: str = "TetherReel-v0",
    *,
    episodes: int = 10,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    passive: bool = False,
    scenarios: Sequence[Scenario] | None = None,
    verbose: bool = False,
) -> dict[str, Any]:
    """Run ``episodes`` episodes of a policy and summarise them.

    Parameters
    ----------
    policy : str or Policy
        A specification (see the module docstring) or an object with ``predict``.
    env_id : str
        Registered env id.
    episodes : int
        Number of episodes (ignored with ``scenarios``: one episode each).
    seed : int
        Episode ``i`` resets with ``seed + i``.
    env_kwargs : dict, optional
        Env constructor arguments (override a trained model's saved ones).
    passive : bool
        Fly a fixed law as the env's passive law, commanding nothing.
    scenarios : sequence of Scenario, optional
        Fly exactly these scenarios (``reset(options={"scenario": ...})``).

    Returns
    -------
    dict
        ``{"policy", "env_id", "env_kwargs", "seed", "episodes": [...], "summary": {...}}``.
    """
    if episodes < 1 and scenarios is None:
        raise ValueError(f"episodes must be at least 1, got {episodes}")
    pol, extra = make_policy(policy, passive=passive)  # the env's arguments may depend on the policy
    kwargs = {**extra, **(env_kwargs or {})}
    env = gym.make(env_id, **kwargs)
    if isinstance(pol, LawPolicy):  # the law's action scaling must be the env's
        pol = LawPolicy(pol.law, env=env)
    elif isinstance(pol, NoCommandPolicy):
        pol = NoCommandPolicy(env)
    cases: list[Scenario | None] = list(scenarios) if scenarios is not None else [None] * episodes
    results = []
    t0 = time.perf_counter()
    for i, scenario in enumerate(cases):
        episode = run_episode(env, pol, seed=seed + i, scenario=scenario)
        results.append(episode)
        if verbose:
            j = episode["metrics"]["objective_J"] if episode["metrics"] else math.nan
            print(f"  episode {i:4d}: J = {j:.4g}", flush=True)
    env.close()
    printable = {k: (v.name if hasattr(v, "name") and not isinstance(v, str) else v) for k, v in kwargs.items()}
    return {
        "policy": policy if isinstance(policy, str) else getattr(pol, "name", type(pol).__name__),
        "passive": passive,
        "env_id": env_id,
        "env_kwargs": {k: (asdict(v) if hasattr(v, "__dataclass_fields__") else v) for k, v in printable.items()},
        "seed": seed,
        "wall_time_s": time.perf_counter() - t0,
        "episodes": results,
        "summary": summarize(results),
    }


def format_summary(summary: dict[str, Any]) -> str:
    """The summary as a text table."""
    lines = [f"{'metric':<22} {'mean':>11} {'std':>11} {'p90':>11} {'median':>11} {'worst':>11}"]
    for key in SUMMARY_KEYS:
        if key in summary:
            s = summary[key]
            cells = " ".join(f"{s[stat]:>11.4g}" for stat in ("mean", "std", "p90", "median", "worst"))
            lines.append(f"{key:<22} {cells}")
    lines.append(
        f"episodes {summary['episodes']}, diverged {summary['diverged']}, truncated {summary['truncated']}"
    )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m agents.evaluate", description=__doc__.splitlines()[0])
    parser.add_argument("--policy", required=True,
                        help="none, llm, lrm, taper, LAW:NAME (a saved design) or the path of a trained model")
    parser.add_argument("--env", default="TetherReel-v0", help="registered env id")
    parser.add_argument("--episodes", type=int, default=10, help="number of episodes")
    parser.add_argument("--seed", type=int, default=0, help="episode i resets with seed + i")
    parser.add_argument("--env-kwargs", type=json.loads, default=None,
                        help='env arguments as JSON, e.g. \'{"n_beads": 50}\'')
    parser.add_argument("--passive", action="store_true",
                        help="fly a fixed law as the env's passive law (physics rate) instead of as a policy")
    parser.add_argument("--json", type=Path, default=None, help="save every episode and the summary here")
    parser.add_argument("--verbose", action="store_true", help="print every episode's J")
    args = parser.parse_args(argv)
    out = evaluate(args.policy, args.env, episodes=args.episodes, seed=args.seed, env_kwargs=args.env_kwargs,
                   passive=args.passive, verbose=args.verbose)
    mode = "passive law" if args.passive else "policy"
    print(f"{out['policy']} ({mode}) on {args.env}, {args.episodes} episodes from seed {args.seed} "
          f"({out['wall_time_s']:.1f} s)")
    print(format_summary(out["summary"]))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1) + "\n")
        print(f"saved {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
