"""The paper's reel laws (and the tapered rate limit) as policies with SB3's ``predict``.

A :class:`LawPolicy` reads the pay-out length and rate from the env's observation (see
:mod:`tether_env.env`) and returns the action that commands the law's brake force (action
mode ``"brake"``) or its rate limit (action mode ``"rate"``) for the next control
interval. It is the law sampled at the control rate, not the passive device: to fly a law
exactly, give it to the env as ``passive_law`` and command nothing (:class:`NoCommandPolicy`).
Both go through the same evaluation loop as a trained agent (:mod:`agents.evaluate`).

Example::

    env = gym.make("TetherReel-v0")
    policy = LLMPolicy.designed("distribution", env=env)
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from tether_env.design import load_design
from tether_env.env import SENSOR_SCALES, TAPER_ACTION_RANGE
from tether_env.laws import LLM, LRM, NoBrake, ReelLaw, TaperedRateLimit

PredictResult = tuple[np.ndarray, Any]


class NoCommandPolicy:
    """Commands nothing: the env then flies its ``passive_law`` exactly.

    The action is the env's ``neutral_action`` (-1 in the ``"brake"`` mode, 0 in the
    ``"taper"`` mode, (0, 1) in the ``"taper_spring"`` mode, (0, 1, -1) in its select mode);
    -1 without an env.
    """

    name = "no-command"

    def __init__(self, env: gym.Env | None = None) -> None:
        neutral = env.unwrapped.neutral_action if env is not None else [-1.0]  # type: ignore[attr-defined]
        self.action = np.asarray(neutral, dtype=np.float32)

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> PredictResult:
        """The neutral action for every observation (single or batched)."""
        obs = np.asarray(observation)
        if obs.ndim == 1:
            return self.action.copy(), state
        return np.tile(self.action, (obs.shape[0], 1)), state


class LawPolicy:
    """A reel law as a policy at the control rate.

    Parameters
    ----------
    law : ReelLaw
        The law whose force (or rate limit) is commanded.
    env : gym.Env, optional
        Take the action scaling (mode, ``force_max_lbf``, ``rate_max_fps``) and the tether
        length from this env; otherwise from the keywords below.
    action : {"brake", "rate", "taper"}
        The env's action mode (``"taper"`` needs ``env``: its passive taper is the reference).
    force_max_lbf : float
        Brake force of action +1 [lbf].
    rate_max_fps : float
        Rate limit of action +1 in the ``"rate"`` mode [ft/s].
    tether_length_ft : float
        Full line length L [ft].
    """

    law_name: ClassVar[str] = ""

    def __init__(
        self,
        law: ReelLaw,
        *,
        env: gym.Env | None = None,
        action: str = "brake",
        force_max_lbf: float = 1000.0,
        rate_max_fps: float = 500.0,
        tether_length_ft: float = 1000.0,
    ) -> None:
        self.taper_reference: TaperedRateLimit | None = None
        self.taper_range = TAPER_ACTION_RANGE
        if env is not None:
            base = env.unwrapped
            action = base.action_mode  # type: ignore[attr-defined]
            if action == "taper":
                self.taper_reference = base.passive_law  # type: ignore[attr-defined]
                self.taper_range = float(base.taper_range)  # type: ignore[attr-defined]
            force_max_lbf = base.force_max_lbf  # type: ignore[attr-defined]
            rate_max_fps = base.rate_max_fps  # type: ignore[attr-defined]
            tether_length_ft = base.base_scenario.tether.length_ft  # type: ignore[attr-defined]
        if action not in ("brake", "rate", "taper"):
            raise ValueError(f"action must be 'brake', 'rate' or 'taper', got {action!r} (in the spring modes "
                             "fly a fixed law as the env's passive law)")
        if action == "rate" and not isinstance(law, (NoBrake, LRM, TaperedRateLimit)):
            raise ValueError(f"{type(law).__name__} has no rate limit to command in the 'rate' action mode")
        if action == "taper" and (self.taper_reference is None or not isinstance(law, TaperedRateLimit)):
            raise ValueError("the 'taper' action mode commands a TaperedRateLimit's deceleration, from an env "
                             "whose passive law is a taper")
        self.law = law
        self.action_mode = action
        self.force_max_lbf = float(force_max_lbf)
        self.rate_max_fps = float(rate_max_fps)
        self.tether_length_ft = float(tether_length_ft)

    @property
    def name(self) -> str:
        """Short description, e.g. ``"lrm(1697.26, 42.62)"``."""
        params = ", ".join(f"{p:.6g}" for p in self.law.design_parameters)
        return f"{self.law.name}({params})" if params else self.law.name

    def command(self, payout_ft: float, payout_rate_fps: float) -> float:
        """The law's command at a pay-out ``s`` [ft] and rate [ft/s]: force [lbf] or rate limit [ft/s]."""
        if self.action_mode == "brake":
            return self.law.force_lbf(payout_ft, payout_rate_fps, self.tether_length_ft)
        if isinstance(self.law, TaperedRateLimit):
            return self.law.rate_limit_fps(payout_ft, self.tether_length_ft)
        if isinstance(self.law, LRM):
            return self.law.r2
        return self.rate_max_fps  # no brake: the highest limit

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> PredictResult:
        """SB3's ``predict``: the action for an observation (single, or a batch of them)."""
        obs = np.asarray(observation, dtype=np.float64)
        batch = obs.reshape(-1, obs.shape[-1])
        if self.action_mode == "taper":  # the law's deceleration relative to the env's taper
            assert self.taper_reference is not None and isinstance(self.law, TaperedRateLimit)
            value = np.clip(math.log(self.law.r1 / self.taper_reference.r1) / math.log(self.taper_range), -1, 1)
            actions_taper = np.full((batch.shape[0], 1), value, dtype=np.float32)
            return (actions_taper[0] if obs.ndim == 1 else actions_taper), state
        top = self.force_max_lbf if self.action_mode == "brake" else self.rate_max_fps
        actions = np.empty((batch.shape[0], 1), dtype=np.float32)
        for i, row in enumerate(batch):
            payout = row[0] * SENSOR_SCALES["payout"]
            rate = row[1] * SENSOR_SCALES["payout_rate"]
            actions[i, 0] = np.clip(2.0 * self.command(payout, rate) / top - 1.0, -1.0, 1.0)
        return (actions[0] if obs.ndim == 1 else actions), state

    @classmethod
    def designed(cls, name: str, **kwargs: Any) -> LawPolicy:
        """The policy of a saved design, e.g. ``LLMPolicy.designed("distribution")``."""
        if not cls.law_name:
            raise ValueError(f"{cls.__name__} has no saved designs")
        return cls(load_design(cls.law_name, name), **kwargs)


class NoBrakePolicy(LawPolicy):
    """No brake: the paper's nominal case."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NoBrake(), **kwargs)


class LRMPolicy(LawPolicy):
    """LRM (Eq. 13) at the control rate; a law object, or R1 [lbf/(ft/s)^2] and R2 [ft/s]."""

    law_name = "lrm"

    def __init__(self, law: ReelLaw | None = None, *, r1: float = 1697.26, r2: float = 42.62, **kwargs: Any) -> None:
        super().__init__(law if law is not None else LRM(r1, r2), **kwargs)


class LLMPolicy(LawPolicy):
    """LLM (Eq. 14) at the control rate; a law object, or R1 [lbf/ft] and R2 [ft]."""

    law_name = "llm"

    def __init__(self, law: ReelLaw | None = None, *, r1: float = 0.2511, r2: float = 314.83, **kwargs: Any) -> None:
        super().__init__(law if law is not None else LLM(r1, r2), **kwargs)


class TaperPolicy(LawPolicy):
    """The tapered rate limit at the control rate; a law object, or R1 [ft/s^2] and R2 [ft/s]."""

    law_name = "taper"

    def __init__(self, law: ReelLaw | None = None, *, r1: float = 60.0, r2: float = 250.0, **kwargs: Any) -> None:
        super().__init__(law if law is not None else TaperedRateLimit(r1, r2), **kwargs)

