"""Reward transforms for training: the objective J spans many orders of magnitude.

:class:`LogObjectiveReward` pays minus the change of ``log J`` of the running objective,
so an episode's undiscounted return is ``log J_0 - log J``: bounded, and an agent that
maximises it minimises the geometric mean of J over scenarios. The env's own reward
(``-dJ``, return ``J_0 - J``) stays in ``info["reward_objective"]``; every evaluation
reports the paper's J from ``info["metrics"]`` whatever the agent trained on.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from .env import DIVERGED_J, TERMS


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


REWARD_WRAPPERS = {"log_objective": LogObjectiveReward}
"""Reward transforms by name (``env_wrapper`` in the training hyperparameters)."""
