"""The batched TetherReel envs as a Stable-Baselines3 ``VecEnv`` (needs the ``train`` extra).

``TetherReelVecEnv.from_id("TetherReelRandom-v1", 16)`` is SB3's ``DummyVecEnv`` of 16
:class:`~tether_env.env.TetherReelEnv` (same seeding, auto-reset and
``terminal_observation``), whose step runs the physics of all 16 in one compiled call
spread over the cores (:mod:`tether_env.vector`). ``TetherReelVecEnv(env_fns)`` takes
constructors like ``DummyVecEnv``'s, each returning
:func:`tether_env.vector.batchable_env` in wrappers that leave the action alone (SB3's
``Monitor``, a reward transform). Wrap the batch in ``VecMonitor`` or ``VecNormalize``
as any ``VecEnv``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

from .registration import ENV_KWARGS
from .vector import batchable_env, check_num_envs, find_prestepped, prestep


class TetherReelVecEnv(DummyVecEnv):
    """``DummyVecEnv`` of batchable TetherReel envs, their physics stepped as one batch."""

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]]) -> None:
        super().__init__(list(env_fns))
        self._batched = [find_prestepped(env) for env in self.envs]

    @classmethod
    def from_id(cls, env_id: str, num_envs: int = 1, **overrides: Any) -> TetherReelVecEnv:
        """The batch of a registered id (:data:`tether_env.registration.ENV_KWARGS`), its arguments overridden."""
        if env_id not in ENV_KWARGS:
            raise ValueError(f"env_id must be one of {list(ENV_KWARGS)}, got {env_id!r}")
        make = functools.partial(batchable_env, **{**ENV_KWARGS[env_id], **overrides})
        return cls([make] * check_num_envs(num_envs))

    def step_wait(self) -> VecEnvStepReturn:
        """``DummyVecEnv.step_wait``, the physics of every sub-env run first in one batch."""
        prestep(self._batched, list(self.actions))
        return super().step_wait()
