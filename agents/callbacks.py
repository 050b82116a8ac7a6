"""SB3 pieces of training: J of finished episodes, the pinned evaluation env, and J beside the fixed laws."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv

from tether_env.params import Scenario
from tether_env.wrappers import ObjectiveReturn, PinnedScenarios

from .evaluate import episode_J, evaluate, evaluation_kwargs, scenario_conditions, summarize
from .scenarios import scenario_set

LOGGED_METRICS = ("objective_J", "J_accel", "J_steady", "J_load", "J_miss", "max_tension_lbf",
                  "max_follower_accel_g", "t_steady_s", "miss_distance_ft")
"""Metrics logged to TensorBoard."""


class EpisodeObjectiveLogger(BaseCallback):
    """Logs J, log10 J and each objective term of the training episodes that finish."""

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", []):
            metrics = info.get("metrics")
            if metrics is not None:
                self.logger.record_mean("episode/log10_J", math.log10(max(metrics["objective_J"], 1e-300)))
                for key in LOGGED_METRICS:
                    self.logger.record_mean(f"episode/{key}", metrics[key])
            if metrics is not None or info.get("diverged"):  # an episode ended
                self.logger.record_mean("episode/diverged", float(info.get("diverged", False)))
        return True


def validation_scenarios(env_id: str, env_kwargs: dict[str, Any], count: int) -> list[Scenario]:
    """What an evaluation flies: the first ``count`` of the validation set, or a fixed-scenario env's own scenario."""
    spec = {**gym.spec(env_id).kwargs, **env_kwargs}
    probe = gym.make(env_id, **evaluation_kwargs(env_kwargs))
    base = probe.unwrapped
    probe.close()
    if spec.get("randomize", False):
        return scenario_set("validation", first=count, n_beads=base.n_beads)  # type: ignore[attr-defined]
    return [base.base_scenario]  # type: ignore[attr-defined]


class ValidationVecEnv(DummyVecEnv):
    """``DummyVecEnv`` flying pinned scenarios in order, every ``reset`` from the first, each return ``-J``.

    Sub-env ``i`` flies a contiguous block of the scenarios, of the size SB3's
    ``evaluate_policy`` asks of it (``(n + i) // num_envs`` episodes), so an
    evaluation of ``n`` episodes flies each scenario once. Each sub-env is the env
    (:class:`~tether_env.wrappers.PinnedScenarios` innermost), the training env wrapper
    and :class:`~tether_env.wrappers.ObjectiveReturn`, and no ``Monitor``: SB3's
    ``evaluate_policy`` would take the Monitor's return, rounded to 1e-6 (the VecEnv's
    float32 rewards keep 7 digits of any J). SB3's evaluation
    and the RL Zoo's Optuna objective then rank by mean J on fixed scenarios; they know
    neither pinned scenarios nor J.
    """

    def __init__(self, env_id: str, env_kwargs: dict[str, Any], scenarios: Sequence[Scenario], num_envs: int = 1,
                 wrapper: Callable[[gym.Env], gym.Env] | None = None) -> None:
        n = len(scenarios)
        if not 1 <= num_envs <= n:
            raise ValueError(f"num_envs must be in [1, {n}] (the scenarios), got {num_envs!r}")
        sizes = [(n + i) // num_envs for i in range(num_envs)]
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)
        blocks = [list(scenarios[s:s + k]) for s, k in zip(starts, sizes, strict=True)]
        physics = evaluation_kwargs(env_kwargs)
        self.pinned = [PinnedScenarios(gym.make(env_id, **physics), block) for block in blocks]
        self.scenarios = list(scenarios)

        def make(i: int) -> Callable[[], gym.Env]:
            def thunk() -> gym.Env:
                env: gym.Env = self.pinned[i]
                if wrapper is not None:
                    env = wrapper(env)
                return ObjectiveReturn(env)
            return thunk

        super().__init__([make(i) for i in range(num_envs)])

    def reset(self) -> Any:
        """Rewind every sub-env to the first scenario of its block, and reset."""
        for env in self.pinned:
            env.rewind()
        return super().reset()

    def finished_metrics(self) -> list[dict[str, Any] | None]:
        """The metrics of the episodes flown since the last reset, one per scenario in order (``None``: no metrics)."""
        out: list[dict[str, Any] | None] = []
        for env in self.pinned:
            if len(env.finished) < len(env.scenarios):
                raise RuntimeError("an evaluation ended before every scenario was flown")
            out += env.finished[: len(env.scenarios)]
        return out


def _validation_env(venv: Any) -> ValidationVecEnv:
    while not isinstance(venv, ValidationVecEnv):
        if not hasattr(venv, "venv"):
            raise ValueError(f"the evaluation env is not a ValidationVecEnv: {venv!r}")
        venv = venv.venv
    return venv


class ObjectiveRecord(BaseCallback):
    """After each evaluation of SB3's ``EvalCallback`` (its ``callback_after_eval``): J beside the fixed laws.

    Reads each scenario's metrics from the evaluation env (a :class:`ValidationVecEnv`),
    flies the fixed laws once as passive laws on the same scenarios, logs the mean and
    median J, each metric's mean, each law's mean J and the win rate against it (``eval/``)
    and writes ``evaluations.json`` in the run folder. SB3's callback records returns
    only; the package compares J with the fixed laws on pinned scenarios.

    Parameters
    ----------
    run_dir : Path
        The run folder.
    env_id, env_kwargs
        The evaluation env.
    baselines : sequence of str
        Fixed laws (specifications of :mod:`agents.evaluate`) flown beside the agent.
    resume_steps : int, optional
        A run resumed from this step count: the evaluations of the run folder's
        ``evaluations.json`` up to it are kept.
    """

    def __init__(self, run_dir: Path, env_id: str, env_kwargs: dict[str, Any], baselines: Sequence[str], *,
                 resume_steps: int | None = None) -> None:
        super().__init__()
        self.run_dir, self.env_id, self.env_kwargs = run_dir, env_id, dict(env_kwargs)
        self.baseline_specs = tuple(baselines)
        self.baselines: dict[str, dict[str, Any]] = {}
        self.history: list[dict[str, Any]] = []
        record = run_dir / "evaluations.json"
        if resume_steps is not None and record.is_file():
            saved = json.loads(record.read_text())
            self.history = [e for e in saved["evaluations"] if e["timesteps"] <= resume_steps]
            self.baselines = saved["baselines"]

    def _fly_baselines(self, scenarios: list[Scenario]) -> None:
        kwargs = {k: v for k, v in evaluation_kwargs(self.env_kwargs).items() if k not in ("passive_law", "interface")}
        for spec in self.baseline_specs:
            out = evaluate(spec, scenarios, env_id=self.env_id, env_kwargs=kwargs)
            self.baselines[spec] = {"summary": out["summary"], "objective_J": [episode_J(e) for e in out["episodes"]]}

    def _on_step(self) -> bool:
        venv = _validation_env(self.parent.eval_env)  # type: ignore[union-attr]
        metrics = venv.finished_metrics()
        episodes = [{"metrics": m, "diverged": m is None, "truncated": False} for m in metrics]
        js = [episode_J(e) for e in episodes]
        if not self.baselines:
            self._fly_baselines(venv.scenarios)
        mean_j = float(np.mean(js))
        summary = summarize(episodes)
        self.logger.record("eval/objective_J_mean", mean_j)
        self.logger.record("eval/objective_J_median", float(np.median(js)))
        for key in LOGGED_METRICS[1:]:
            if key in summary:
                self.logger.record(f"eval/{key}_mean", summary[key]["mean"])
        wins = {}
        for spec, base in self.baselines.items():
            name = spec.replace(":", "_")
            self.logger.record(f"eval/baseline_{name}_J_mean", float(np.mean(base["objective_J"])))
            wins[spec] = float(np.mean([a < b for a, b in zip(js, base["objective_J"], strict=True)]))
            self.logger.record(f"eval/win_rate_vs_{name}", wins[spec])
        self.history.append({"timesteps": self.num_timesteps, "objective_J_mean": mean_j, "objective_J": js,
                             "win_rate": wins, "summary": summary})
        record = {"scenarios": [scenario_conditions(s) for s in venv.scenarios], "baselines": self.baselines,
                  "evaluations": self.history}
        scratch = self.run_dir / "evaluations.json.part"  # an interrupt mid-write leaves the last record whole
        scratch.write_text(json.dumps(record, indent=1) + "\n")
        os.replace(scratch, self.run_dir / "evaluations.json")
        best = min(e["objective_J_mean"] for e in self.history)
        baseline_text = ", ".join(f"{s} {np.mean(b['objective_J']):.4g}" for s, b in self.baselines.items())
        print(f"eval at {self.num_timesteps} steps: mean J {mean_j:.4g} (best {best:.4g}); {baseline_text}",
              flush=True)
        return True
