"""Wrappers for training and evaluation: reward transforms, and episodes on pinned scenarios.

The objective J spans many orders of magnitude. :class:`LogObjectiveReward` pays minus
the change of ``log J`` of the running objective, so an episode's undiscounted return is
``log J_0 - log J``: bounded, and an agent that maximises it minimises the geometric mean
of J over scenarios. The env's own reward (``-dJ``, return ``J_0 - J``) stays in
``info["reward_objective"]``; every evaluation reports the paper's J from
``info["metrics"]`` whatever the agent trained on.

For evaluation by tools that rank by mean return: :class:`PinnedScenarios` flies a fixed
list of scenarios in order, and :class:`ObjectiveReturn` makes an episode's return ``-J``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from .env import DIVERGED_J, TERMS
from .params import Scenario


class LogObjectiveReward(gym.Wrapper[np.ndarray, np.ndarray, np.ndarray, np.ndarray]):
    """Reward ``-(log J_t - log J_{t-1})`` of the running objective ``J_t`` (see the module docstring).

    Parameters
    ----------
    env : gym.Env
        A ``TetherReel`` env (or a wrapper of one).
    scale : float
        Factor on the reward [-].
    """

    def __init__(self, env: gym.Env, scale: float = 1.0) -> None:
        super().__init__(env)
        if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale > 0.0):
            raise ValueError(f"scale must be a positive finite number, got {scale!r}")
        self.scale = float(scale)
        self._log_j = 0.0

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the env and the running log J."""
        obs, info = self.env.reset(**kwargs)
        self._log_j = math.log(self.env.unwrapped.initial_objective)  # type: ignore[attr-defined]
        return obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Step the env; the reward is minus the change of log J."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        running = DIVERGED_J if info.get("diverged") else sum(info[f"J_{name}"] for name in TERMS)
        log_j = math.log(max(running, 1e-300))
        info["reward_objective"] = reward
        new_reward = -self.scale * (log_j - self._log_j)
        self._log_j = log_j
        return obs, new_reward, terminated, truncated, info


class ObjectiveReturn(gym.Wrapper[np.ndarray, np.ndarray, np.ndarray, np.ndarray]):
    """Reward ``-J`` when an episode ends and zero before: the undiscounted return is ``-J``.

    J is ``info["metrics"]["objective_J"]``, or :data:`~tether_env.env.DIVERGED_J` for an
    episode without metrics (diverged or truncated), whatever the wrappers inside did to
    the reward. A tool that ranks by mean return (SB3's ``EvalCallback``, the RL Zoo's
    Optuna objective) then ranks by minus the mean J.
    """

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Step the env; the reward is ``-J`` at the episode's end, else zero."""
        obs, _, terminated, truncated, info = self.env.step(action)
        reward = 0.0
        if terminated or truncated:
            metrics = info.get("metrics")
            reward = -(float(metrics["objective_J"]) if metrics is not None else DIVERGED_J)
        return obs, reward, terminated, truncated, info


class PinnedScenarios(gym.Wrapper[np.ndarray, np.ndarray, np.ndarray, np.ndarray]):
    """Each reset flies the next of a list of scenarios; :meth:`rewind` starts the list again.

    A reset given ``options={"scenario": ...}`` flies that one instead. The metrics of
    every episode that ends (``info["metrics"]``, ``None`` for one that diverged or was
    truncated) are kept in :attr:`finished` until the next rewind. This lets a tool that
    only calls ``reset`` and ``step`` (SB3's ``evaluate_policy``) fly a pinned evaluation
    set, every time in the same order.

    Parameters
    ----------
    env : gym.Env
        A ``TetherReel`` env (or a wrapper of one).
    scenarios : sequence of Scenario
        The scenarios, flown in this order (and again from the first after the last).
    """

    def __init__(self, env: gym.Env, scenarios: Sequence[Scenario]) -> None:
        super().__init__(env)
        if len(scenarios) == 0 or not all(isinstance(s, Scenario) for s in scenarios):
            raise ValueError(f"scenarios must be a non-empty sequence of Scenario, got {scenarios!r}")
        self.scenarios = tuple(scenarios)
        self.finished: list[dict[str, Any] | None] = []
        self._next = 0

    def rewind(self) -> None:
        """Fly the first scenario at the next reset; forget the finished episodes."""
        self._next = 0
        self.finished = []

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the env to the next scenario of the list (or to ``options["scenario"]``)."""
        options = dict(options or {})
        if "scenario" not in options:
            options["scenario"] = self.scenarios[self._next % len(self.scenarios)]
            self._next += 1
        return self.env.reset(seed=seed, options=options)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Step the env; an episode that ends leaves its metrics in :attr:`finished`."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            self.finished.append(info.get("metrics"))
        return obs, float(reward), terminated, truncated, info


