"""One evaluation loop for every policy, fixed law or trained model, on pinned scenarios.

``python -m agents.evaluate --policy POLICY [--scenarios SET] [--first K] [--env ID] [--held] [--json PATH]``

POLICY is ``none``, ``llm``, ``lrm`` or ``taper`` (default parameters: the paper's for LLM
and LRM), ``llm:NAME``, ``lrm:NAME`` or ``taper:NAME`` (a saved design, such as
``llm:distribution``; names in :mod:`tether_env.design`), ``taper:scheduled`` (the taper
with R1 set from the scenario's conditions, :mod:`tether_env.schedule`: privileged), the
path of a trained model (``.zip``), or ``slew:D:MODEL.zip``, a trained model whose action moves
at most ``D`` per control step (:mod:`agents.slew`).

Every policy of an evaluation flies the same list of scenarios: ``--scenarios`` names it
(:func:`agents.scenarios.scenario_set`: ``validation``, the default, ``test``,
``design_point`` or ``seed:N:COUNT``), ``--first K`` keeps its first ``K``, and episode
``i`` resets with ``options={"scenario": scenarios[i]}``. A trained model flies in the env
it was trained in, with its physics arguments (bead count, brake interface, passive law,
observation), or with those its training's evaluations flew (the Zoo's
``--eval-env-kwargs``, which replace the training's: a run trained at a coarse bead count
and evaluated at a fine one), and without its training-only ones (scenario sampling, design-point mixing:
:data:`~tether_env.env.SCENARIO_SAMPLING_ARGUMENTS`). A fixed law flies as the env's
passive law at the physics rate, commanding nothing, exactly as
:func:`tether_env.simulate` flies it; with ``--held`` it is instead sampled at the control
rate and held through the env's brake interface (:mod:`agents.baselines`).

The printout gives the mean, standard deviation, 90th percentile, median and worst of J
and of each metric; the JSON holds, under ``"episodes"``, each episode's scenario and
``"metrics"`` (the simulator's keys), and a ``"summary"``. An episode without metrics
(diverged, or truncated by flight time) counts as :data:`~tether_env.metrics.DIVERGED_J`
and is counted in the summary.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

import tether_env  # noqa: F401  (registers the envs)
from tether_env.design import passive_law_from_spec
from tether_env.env import SCENARIO_SAMPLING_ARGUMENTS
from tether_env.laws import ReelLaw
from tether_env.metrics import DIVERGED_J
from tether_env.params import Scenario
from tether_env.schedule import PassiveLaw, ScheduledLaw

from .baselines import LawPolicy, NoCommandPolicy
from .scenarios import CONDITIONS, scenario_set
from .slew import SlewLimitedPolicy, parse_slew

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
    """The four off-design conditions of a scenario and its bead count (JSON-ready)."""
    return {**{key: float(getattr(scenario, key)) for key in CONDITIONS}, "n_beads": scenario.n_beads}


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
    """An episode's J, :data:`~tether_env.metrics.DIVERGED_J` if it has no metrics (diverged or truncated)."""
    metrics = episode["metrics"]
    return float(metrics["objective_J"]) if metrics is not None else DIVERGED_J


def statistics(values: Sequence[float], *, worst: str = "max") -> dict[str, float]:
    """Mean, standard deviation, 90th percentile, median and worst (``"max"`` or ``"min"``) of some values."""
    arr = np.asarray(values, dtype=float)
    if arr.size == 0:
        raise ValueError("statistics of no value")
    return {
        "mean": float(arr.mean()),
        "std": float(arr.std()),
        "p90": float(np.percentile(arr, 90)),
        "median": float(np.median(arr)),
        "worst": float(arr.max() if worst == "max" else arr.min()),
    }


def summarize(episodes: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """:func:`statistics` of J and each metric over finished episodes, and the counts of the others."""
    finished = [e["metrics"] for e in episodes if e["metrics"] is not None]
    out: dict[str, Any] = {
        "episodes": len(episodes),
        "diverged": sum(e["diverged"] for e in episodes),
        "truncated": sum(e["truncated"] for e in episodes),
    }
    for key in SUMMARY_KEYS:
        if finished:
            out[key] = statistics([m[key] for m in finished], worst="min" if key == "deployed" else "max")
    return out


@dataclass
class PolicySpec:
    """A policy and the env it flies in (see :func:`make_policy`)."""

    policy: Policy | None
    """The policy, or None for a fixed law that needs its env first (:class:`LawPolicy`, :class:`NoCommandPolicy`)."""
    law: PassiveLaw | None
    """The fixed law (or scheduled law), if the policy is one."""
    env_id: str | None
    """The env a trained model was trained in (None: any)."""
    env_kwargs: dict[str, Any]
    """Env arguments the policy needs."""
    name: str


def make_policy(spec: str | Policy, *, held: bool = False) -> PolicySpec:
    """A policy from a specification (see the module docstring) and the env it needs.

    A fixed law flies as the passive law of a brake-force env (``held=False``) or as a
    :class:`~agents.baselines.LawPolicy` through the env's interface (``held=True``). A
    trained model keeps its training env's id and arguments (:func:`evaluate` drops the
    scenario sampling among them).
    """
    if not isinstance(spec, str):
        return PolicySpec(spec, None, None, {}, getattr(spec, "name", type(spec).__name__))
    if (slew := parse_slew(spec)) is not None:
        max_change, model = slew
        if Path(model).suffix != ".zip":
            raise ValueError(f"{spec}: a slew limit applies to a trained model (.zip), got {model!r}")
        inner = make_policy(model, held=held)
        return replace(inner, policy=SlewLimitedPolicy(inner.policy, max_change), name=spec)
    if Path(spec).suffix == ".zip":
        if held:
            raise ValueError("--held applies to fixed laws, not to a trained model")
        from .trained import load_trained

        policy, config = load_trained(spec)
        # the Zoo's --eval-env-kwargs replace the training's, not add to them
        env_kwargs = dict(config.get("eval_env_kwargs") or config.get("env_kwargs", {}))
        trained: Policy = policy
        if (limit := config.get("training_max_action_change")) is not None:  # the limit it learned under
            trained = SlewLimitedPolicy(policy, limit)
        return PolicySpec(trained, None, config.get("env"), env_kwargs, spec)
    law = passive_law_from_spec(spec)
    if held:
        if isinstance(law, ScheduledLaw):
            raise ValueError(f"--held: {spec} is set per scenario, so it flies as the passive law only")
        return PolicySpec(None, law, None, {}, spec)
    return PolicySpec(None, law, None, {"passive_law": law, "interface": "brake_force"}, spec)


TRAINING_ONLY = (*SCENARIO_SAMPLING_ARGUMENTS, "tail_beads")
"""Env arguments an evaluation leaves out: it pins its scenarios and flies the full flight, never a coarse tail."""


def evaluation_kwargs(env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """An env's arguments less :data:`TRAINING_ONLY`: those of its evaluation."""
    return {k: v for k, v in env_kwargs.items() if k not in TRAINING_ONLY}


def evaluate(
    policy: str | Policy,
    scenarios: str | Sequence[Scenario] = "validation",
    *,
    first: int | None = None,
    env_id: str | None = None,
    env_kwargs: dict[str, Any] | None = None,
    held: bool = False,
    verbose: bool = False,
) -> dict[str, Any]:
    """Fly a policy on pinned scenarios and summarise the episodes.

    Parameters
    ----------
    policy : str or Policy
        A specification (see the module docstring) or an object with ``predict``.
    scenarios : str or sequence of Scenario
        A set specification (:func:`agents.scenarios.scenario_set`) or the scenarios themselves.
    first : int, optional
        Fly only the first ``first`` scenarios.
    env_id : str, optional
        Registered env id; a trained model's own by default, else ``TetherReelRandom-v1``.
    env_kwargs : dict, optional
        Env constructor arguments, over the policy's own (a model's physics arguments,
        a fixed law's passive law). Scenario sampling arguments are dropped: the
        scenarios are pinned.
    held : bool
        Fly a fixed law sampled at the control rate through the env's interface.

    Returns
    -------
    dict
        ``{"policy", "mode", "held", "env_id", "env_kwargs", "scenarios", "episodes": [...], "summary": {...}}``.
    """
    spec = make_policy(policy, held=held)
    if isinstance(scenarios, str):
        n_beads = (env_kwargs or {}).get("n_beads", spec.env_kwargs.get("n_beads", 100))
        cases, label = scenario_set(scenarios, first=first, n_beads=n_beads), scenarios
    else:
        cases, label = list(scenarios)[:first], "given"
    if not cases:
        raise ValueError("scenarios: no scenario to fly")
    env_id = env_id or spec.env_id or "TetherReelRandom-v1"
    kwargs = {**spec.env_kwargs, **(env_kwargs or {})}
    kwargs = evaluation_kwargs(kwargs)
    env = gym.make(env_id, **kwargs)
    pol: Policy
    if isinstance(spec.policy, SlewLimitedPolicy):
        pol = spec.policy.starting_at(env.unwrapped.neutral_action)  # type: ignore[attr-defined]
    elif spec.policy is not None:
        pol = spec.policy
    elif held:
        assert isinstance(spec.law, ReelLaw)  # make_policy refuses a scheduled law held
        pol = LawPolicy(spec.law, env=env)
    else:
        pol = NoCommandPolicy(env)
    results = []
    t0 = time.perf_counter()
    for i, scenario in enumerate(cases):
        episode = run_episode(env, pol, seed=i, scenario=scenario)
        results.append(episode)
        if verbose:
            print(f"  episode {i:4d}: J = {episode_J(episode):.4g}", flush=True)
    env.close()
    return {
        "policy": spec.name,
        "mode": "policy" if spec.law is None else ("held policy" if held else "passive law"),
        "held": held,
        "env_id": env_id,
        "env_kwargs": {k: _json_ready(v) for k, v in kwargs.items()},
        "scenarios": label if first is None else f"{label}[:{first}]",
        "wall_time_s": time.perf_counter() - t0,
        "episodes": results,
        "summary": summarize(results),
    }


def _json_ready(value: Any) -> Any:
    """An env argument as JSON: a law by its class and fields, a dataclass as a dict."""
    if isinstance(value, ReelLaw):
        fields = asdict(value) if hasattr(value, "__dataclass_fields__") else {}  # type: ignore[call-overload]
        return {"law": value.name, **fields}
    if hasattr(value, "__dataclass_fields__"):
        return asdict(value)
    return value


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
    parser.add_argument("--scenarios", default="validation",
                        help="validation (default), test, design_point or seed:N:COUNT")
    parser.add_argument("--first", type=int, default=None, help="fly only the first K scenarios of the set")
    parser.add_argument("--env", default=None,
                        help="registered env id (default: a trained model's own, else TetherReelRandom-v1)")
    parser.add_argument("--env-kwargs", type=json.loads, default=None,
                        help='env arguments as JSON, e.g. \'{"n_beads": 50}\'')
    parser.add_argument("--held", action="store_true",
                        help="fly a fixed law sampled at the control rate through the env's interface, "
                             "instead of as the passive law at the physics rate")
    parser.add_argument("--json", type=Path, default=None, help="save every episode and the summary here")
    parser.add_argument("--verbose", action="store_true", help="print every episode's J")
    args = parser.parse_args(argv)
    try:
        out = evaluate(args.policy, args.scenarios, first=args.first, env_id=args.env, env_kwargs=args.env_kwargs,
                       held=args.held, verbose=args.verbose)
    except ValueError as err:
        parser.error(str(err))
    print(f"{out['policy']} ({out['mode']}) on {out['env_id']}, scenarios {out['scenarios']}, "
          f"{len(out['episodes'])} episodes ({out['wall_time_s']:.1f} s)")
    print(format_summary(out["summary"]))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1) + "\n")
        print(f"saved {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
