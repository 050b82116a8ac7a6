"""Registration of the environments with Gymnasium (on ``import tether_env``)."""

from __future__ import annotations

import gymnasium as gym

MAX_EPISODE_STEPS = 2000
"""Truncation by ``TimeLimit``: 200 s of flight at the default 0.1 s control interval, far past impact."""

ENV_IDS = ("TetherReel-v0", "TetherReelRandom-v0")


def register_envs() -> None:
    """Register ``TetherReel-v0`` (the paper's design point) and ``TetherReelRandom-v0`` (randomised)."""
    for env_id, kwargs in (("TetherReel-v0", {}), ("TetherReelRandom-v0", {"randomize": True})):
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="tether_env.env:TetherReelEnv",
                max_episode_steps=MAX_EPISODE_STEPS,
                kwargs=kwargs,
            )
