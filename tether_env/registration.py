"""Registration of the environments with Gymnasium (on ``import tether_env``).

Each variant is an id with its arguments, as Gymnasium registers ``LunarLanderContinuous``:
the brake force (the headline action), the rate set-point and the residual on the
distribution-wide taper, each at the design point and randomised. Interfaces are given
by their JSON-ready specification (:func:`tether_env.interfaces.interface_from_spec`), so
every spec serialises. No ``max_episode_steps``: the env truncates by flight time. ``gym.make``
builds :func:`tether_env.vector.batchable_env`: the :class:`~tether_env.env.TetherReelEnv`
(``env.unwrapped``) in a layer that steps it unchanged until a batch has stepped it, so
the envs any tool makes from an id (the RL Zoo's, SB3's ``make_vec_env``) can be batched
(:class:`tether_env.sb3.TetherReelVecEnv`). Each id's
``vector_entry_point`` is :class:`tether_env.vector.TetherReelVectorEnv`, so
``gym.make_vec(id, num_envs=N)`` steps the N envs' physics in one batch.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

RESIDUAL = {"interface": {"name": "law_scale", "parameter": "r1", "factor": 4.0}, "passive_law": "taper:distribution"}
"""Arguments of the residual on the distribution-wide taper: a scale on its deceleration R1."""
RATE = {"interface": {"name": "rate_setpoint", "rate_max_fps": 500.0}}
"""Arguments of the rate set-point with no passive law."""

ENV_KWARGS: dict[str, dict[str, Any]] = {
    "TetherReel-v1": {},
    "TetherReelRandom-v1": {"randomize": True},
    "TetherReelRate-v1": dict(RATE),
    "TetherReelRateRandom-v1": {**RATE, "randomize": True},
    "TetherReelResidual-v1": dict(RESIDUAL),
    "TetherReelResidualRandom-v1": {**RESIDUAL, "randomize": True},
}
"""Every registered id and its arguments."""
ENV_IDS = tuple(ENV_KWARGS)


def register_envs() -> None:
    """Register every id of :data:`ENV_KWARGS` (see the module docstring)."""
    for env_id, kwargs in ENV_KWARGS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="tether_env.vector:batchable_env",
                vector_entry_point="tether_env.vector:TetherReelVectorEnv",
                kwargs=kwargs,
            )
