"""The paper's reel laws (and the tapered rate limit) as policies with SB3's ``predict``.

A :class:`LawPolicy` reads the pay-out length and rate from the env's observation (see
:mod:`tether_env.env`) and returns the action with which the env's brake interface
applies the law for the next control interval (its force, or its rate limit). It is the
law sampled at the control rate and held, not the passive device: to fly a law exactly,
give it to the env as ``passive_law`` and command nothing (:class:`NoCommandPolicy`), as
the evaluation does by default.
Both go through the same evaluation loop as a trained agent (:mod:`agents.evaluate`).

Example::

    env = gym.make("TetherReel-v1")
    policy = LLMPolicy.designed("distribution", env=env)
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from tether_env.design import load_design
from tether_env.env import SENSOR_SCALES
from tether_env.interfaces import BrakeForce, BrakeInterface
from tether_env.laws import CLUTCH_GAIN, LLM, LRM, NoBrake, ReelLaw, TaperedRateLimit

PredictResult = tuple[np.ndarray, Any]


class NoCommandPolicy:
    """Commands nothing: the env then flies its ``passive_law`` exactly.

    The action is the env's ``neutral_action`` (its brake interface's: -1 for the brake
    force, 0 for a law scale); -1 without an env.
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
    """A reel law as a policy at the control rate, through the env's brake interface.

    Every control interval it reads the pay-out length and rate from the observation and
    returns the action with which the interface flies the law
    (:meth:`~tether_env.interfaces.BrakeInterface.action_for`): the law's force for
    :class:`~tether_env.interfaces.BrakeForce`, its rate limit for
    :class:`~tether_env.interfaces.RateSetpoint`, its parameter relative to the passive
    law's for :class:`~tether_env.interfaces.LawScale`.

    Parameters
    ----------
    law : ReelLaw
        The law to fly.
    env : gym.Env, optional
        Take the interface, the passive law and the tether length from this env;
        otherwise the keywords below.
    interface : BrakeInterface, optional
        The brake interface (a :class:`~tether_env.interfaces.BrakeForce` by default).
    passive_law : ReelLaw, optional
        The env's passive law (no brake by default).
    tether_length_ft : float
        Full line length L [ft].
    """

    law_name: ClassVar[str] = ""

    def __init__(
        self,
        law: ReelLaw,
        *,
        env: gym.Env | None = None,
        interface: BrakeInterface | None = None,
        passive_law: ReelLaw | None = None,
        tether_length_ft: float = 1000.0,
    ) -> None:
        if env is not None:
            base = env.unwrapped
            interface = base.interface  # type: ignore[attr-defined]
            passive_law = base.passive_law  # type: ignore[attr-defined]
            tether_length_ft = base.base_scenario.tether.length_ft  # type: ignore[attr-defined]
        self.law = law
        self.interface = interface if interface is not None else BrakeForce()
        self.passive_law = passive_law if passive_law is not None else NoBrake()
        self.tether_length_ft = float(tether_length_ft)
        self.action_at(0.0, 0.0)  # a law the interface cannot fly raises ValueError here

    @property
    def name(self) -> str:
        """Short description, e.g. ``"lrm(1697.26, 42.62)"``."""
        params = ", ".join(f"{p:.6g}" for p in self.law.design_parameters)
        return f"{self.law.name}({params})" if params else self.law.name

    def action_at(self, payout_ft: float, payout_rate_fps: float) -> np.ndarray:
        """The action at a pay-out ``s`` [ft] and rate [ft/s]."""
        return self.interface.action_for(self.law, self.passive_law, payout_ft, payout_rate_fps,
                                         self.tether_length_ft)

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
        actions = np.stack([
            self.action_at(row[0] * SENSOR_SCALES["payout"], row[1] * SENSOR_SCALES["payout_rate"]) for row in batch
        ])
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

    def __init__(self, law: ReelLaw | None = None, *, r1: float = CLUTCH_GAIN, r2: float = LRM.r2,
                 **kwargs: Any) -> None:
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

