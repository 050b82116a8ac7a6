"""A slew-rate limit on a trained policy: each action within ``D`` of the last one applied.

A policy specification ``slew:D:MODEL.zip`` (:func:`agents.evaluate.make_policy`) flies the
trained model ``MODEL.zip`` with its every action moved at most ``D`` per control step from
the one applied before it, starting from the env's neutral action. A residual that
alternates its action from one step to the next jerks the clutch's rate limit and can
snatch the line on a fast, heavy drop; the limit keeps the network as it was trained and
bounds how fast its command can move.

:class:`agents.slew_env.SlewLimitVecEnv` puts the same limit in the training loop, as a vector env wrapper
(``vec_env_wrapper`` of the RL Zoo's hyperparameters), so the network learns under it. A model
trained so flies with its limit wherever it is loaded (:func:`training_slew_limit`, read by
:func:`agents.evaluate.make_policy`). Neither SB3 nor Gymnasium has a stateful filter on an
action (Gymnasium's ``ClipAction`` clips to fixed bounds), hence these classes; the wrapper
has its own module, as it needs SB3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

PREFIX = "slew:"


def slew_prefix(max_change: float) -> str:
    """``slew:D:``, to put before a model's path (or a study folder's); ``D`` checked by :func:`check_max_change`."""
    return f"{PREFIX}{check_max_change(max_change):g}:"


def parse_slew(spec: str) -> tuple[float, str] | None:
    """``(D, MODEL)`` of a ``slew:D:MODEL`` specification, None for any other.

    Raises a ``ValueError`` naming ``D`` and its range (0, 2] if it is not a number in it.
    """
    if not spec.startswith(PREFIX):
        return None
    limit, sep, model = spec[len(PREFIX):].partition(":")
    try:
        max_change = float(limit)
    except ValueError:
        max_change = math.nan
    if not sep or not model:
        raise ValueError(f"a slew specification is slew:D:MODEL.zip, got {spec!r}")
    return check_max_change(max_change), model


def check_max_change(max_change: float) -> float:
    """``max_change`` [action units per control step], or a ``ValueError`` naming its range (0, 2]."""
    if not (isinstance(max_change, (int, float)) and math.isfinite(max_change) and 0.0 < max_change <= 2.0):
        raise ValueError(f"max_change (D of slew:D:MODEL) must be in (0, 2], got {max_change!r}")
    return float(max_change)


def limit_change(action: np.ndarray, last: np.ndarray, max_change: float) -> np.ndarray:
    """``action`` moved at most ``max_change`` from ``last`` in each component (float32)."""
    return np.clip(np.asarray(action, dtype=np.float32), last - max_change, last + max_change).astype(np.float32)


@dataclass(frozen=True)
class SlewLimitedPolicy:
    """A policy whose action moves at most ``max_change`` per step from the last one applied.

    Its recurrent state, as SB3's ``predict`` passes it, is ``(inner state, last action)``;
    an episode start (``episode_start`` true, or no state) limits the first action around
    ``start``, or takes it as it is if ``start`` is None.
    """

    policy: Any
    """The policy (SB3's ``predict`` signature)."""
    max_change: float
    """Largest change of any action component in one step [action units, of a range -1 to 1]."""
    start: np.ndarray | None = None
    """The action an episode starts from (the env's neutral action), or None."""

    def __post_init__(self) -> None:
        check_max_change(self.max_change)

    def starting_at(self, start: np.ndarray) -> SlewLimitedPolicy:
        """The same limit, each episode starting from ``start`` (the env's neutral action)."""
        return SlewLimitedPolicy(self.policy, self.max_change, np.asarray(start, dtype=np.float32))

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """The inner policy's action, moved at most ``max_change`` from the last one applied."""
        new_episode = state is None or (episode_start is not None and bool(np.any(episode_start)))
        inner_state, last = (None, self.start) if new_episode else state
        action, inner_state = self.policy.predict(observation, state=inner_state, episode_start=episode_start,
                                                  deterministic=deterministic)
        action = np.asarray(action, dtype=np.float32) if last is None else limit_change(action, last, self.max_change)
        return action, (inner_state, action)


WRAPPER_NAME = "agents.slew_env.SlewLimitVecEnv"
"""How the RL Zoo's ``vec_env_wrapper`` names :class:`agents.slew_env.SlewLimitVecEnv`."""


def training_slew_limit(hyperparams: dict[str, Any]) -> float | None:
    """The ``max_change`` of a :class:`~agents.slew_env.SlewLimitVecEnv` in ``vec_env_wrapper``, or None.

    ``hyperparams`` are the RL Zoo's (a run's ``config.yml``): its ``vec_env_wrapper`` is one
    wrapper or a list, each a name or ``{name: kwargs}``.
    """
    wrappers = hyperparams.get("vec_env_wrapper")
    for wrapper in wrappers if isinstance(wrappers, list) else [wrappers]:
        if wrapper == WRAPPER_NAME:
            raise ValueError(f"vec_env_wrapper: {WRAPPER_NAME} needs its max_change, as {{{WRAPPER_NAME!r}: "
                             f"{{'max_change': D}}}}")
        if isinstance(wrapper, dict) and WRAPPER_NAME in wrapper:
            return check_max_change((wrapper[WRAPPER_NAME] or {}).get("max_change", math.nan))
    return None
