"""Brake interfaces: how an env action reaches the reel.

An interface maps a normalised action ``a`` in [-1, 1]^size to the kernel's brake
coefficient vector (:mod:`tether_env.laws`), starting from the passive law's
coefficients, which act at every physics step while the command is held. The env
clips and checks the action, then calls :meth:`BrakeInterface.coefficients`, which
scales it with :meth:`BrakeInterface.command`: the one place an action is scaled (a trace
or a log reads the command in physical units from the same method). Each interface is a
small frozen object composed with a passive law at construction; adding one touches this
file alone.

- :class:`BrakeForce`: a brake force ``u * force_max_lbf``, ``u = (a + 1) / 2``, on top
  of the passive law (the env's headline action).
- :class:`RateSetpoint`: a pay-out rate limit ``u * rate_max_fps`` held by a stiff clutch
  at the physics rate (a winch controller's inner loop).
- :class:`LawScale`: a passive law's parameter times ``factor**a`` (a residual on a
  designed law).

:attr:`BrakeInterface.neutral` is the action that commands nothing beyond the passive
law: the env then flies the passive law as :func:`tether_env.simulate` does (exactly for
:class:`BrakeForce` and :class:`LawScale`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from .laws import B_COMMAND, B_RATE_CAP, B_RATE_GAIN, CLUTCH_GAIN, LRM, NoBrake, ReelLaw, TaperedRateLimit
from .params import check_range
from .units import FOOT_M, lbf_per_fps2_to_si, lbf_to_n


@runtime_checkable
class BrakeInterface(Protocol):
    """How an action in [-1, 1]^size reaches the reel (see the module docstring)."""

    name: ClassVar[str]
    size: ClassVar[int]
    """Action entries the interface reads."""

    @property
    def neutral(self) -> np.ndarray:
        """The action that leaves the passive law alone (float32, shape ``(size,)``)."""
        ...

    def check(self, passive: ReelLaw) -> None:
        """Raise ``ValueError`` if the interface cannot act on this passive law."""
        ...

    def command(self, action: np.ndarray) -> float:
        """The command of a clipped action in the interface's units: lbf, ft/s, or a scale [-] on a law's parameter."""
        ...

    def coefficients(self, action: np.ndarray, passive: ReelLaw, tether_length_ft: float) -> np.ndarray:
        """The kernel's brake coefficients (SI) for a clipped action on top of the passive law."""
        ...

    def action_for(self, law: ReelLaw, passive: ReelLaw, payout_ft: float, payout_rate_fps: float,
                   tether_length_ft: float) -> np.ndarray:
        """The action with which the interface flies ``law`` at a state, sampled at the control rate."""
        ...


def _unit(a: float) -> float:
    """``u = (a + 1) / 2`` in [0, 1] of an action entry in [-1, 1]."""
    return 0.5 * (a + 1.0)


def _action(u: float) -> np.ndarray:
    """The action entry ``2 u - 1`` of ``u`` in [0, 1], clipped, as a float32 array."""
    return np.array([np.clip(2.0 * u - 1.0, -1.0, 1.0)], dtype=np.float32)


@dataclass(frozen=True)
class BrakeForce:
    """A brake force ``(a + 1) / 2 * force_max_lbf`` [lbf] on top of the passive law.

    The default ``force_max_lbf`` (1000 lbf) exceeds the largest force the paper's laws
    apply at the design point (LRM 421 lbf, LLM 173 lbf).
    """

    force_max_lbf: float = 1000.0
    """Brake force of ``a = +1`` [lbf], in (0, 1e5]."""
    name: ClassVar[str] = "brake_force"
    size: ClassVar[int] = 1

    def __post_init__(self) -> None:
        check_range("force_max_lbf", self.force_max_lbf, 0.0, 1e5, low_open=True)

    @property
    def neutral(self) -> np.ndarray:  # noqa: D102
        return np.array([-1.0], dtype=np.float32)

    def check(self, passive: ReelLaw) -> None:  # noqa: D102
        pass

    def command(self, action: np.ndarray) -> float:
        """The brake force [lbf]."""
        return _unit(float(action[0])) * self.force_max_lbf

    def coefficients(self, action: np.ndarray, passive: ReelLaw, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        b = passive.coefficients(tether_length_ft)
        b[B_COMMAND] = lbf_to_n(self.command(action))
        return b

    def action_for(self, law: ReelLaw, passive: ReelLaw, payout_ft: float, payout_rate_fps: float,  # noqa: D102
                   tether_length_ft: float) -> np.ndarray:
        return _action(law.force_lbf(payout_ft, payout_rate_fps, tether_length_ft) / self.force_max_lbf)


@dataclass(frozen=True)
class RateSetpoint:
    """A pay-out rate limit ``(a + 1) / 2 * rate_max_fps`` [ft/s], held by a stiff clutch.

    The clutch resists a rate above the limit with ``G (s_dot - limit)^2`` at every
    physics step (the LRM's mechanism, Eq. 13, with a moving threshold). The command
    replaces the passive law's rate cap; its length terms and taper stay. ``G`` is the
    passive law's own rate gain, or ``clutch_gain`` if it has none.
    """

    rate_max_fps: float = 500.0
    """Rate limit of ``a = +1`` [ft/s], in (0, 5000]."""
    clutch_gain: float = CLUTCH_GAIN
    """Gain G of the clutch [lbf/(ft/s)^2] when the passive law has no rate term."""
    name: ClassVar[str] = "rate_setpoint"
    size: ClassVar[int] = 1

    def __post_init__(self) -> None:
        check_range("rate_max_fps", self.rate_max_fps, 0.0, 5000.0, low_open=True)
        check_range("clutch_gain", self.clutch_gain, 0.0, 1e9, low_open=True)

    @property
    def neutral(self) -> np.ndarray:
        """+1: the highest limit, ``rate_max_fps`` (the passive law exactly only while the rate stays below it)."""
        return np.array([1.0], dtype=np.float32)

    def check(self, passive: ReelLaw) -> None:  # noqa: D102
        pass

    def command(self, action: np.ndarray) -> float:
        """The pay-out rate limit [ft/s]."""
        return _unit(float(action[0])) * self.rate_max_fps

    def coefficients(self, action: np.ndarray, passive: ReelLaw, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        b = passive.coefficients(tether_length_ft)
        if b[B_RATE_GAIN] <= 0.0:
            b[B_RATE_GAIN] = lbf_per_fps2_to_si(self.clutch_gain)
        b[B_RATE_CAP] = self.command(action) * FOOT_M
        return b

    def action_for(self, law: ReelLaw, passive: ReelLaw, payout_ft: float, payout_rate_fps: float,  # noqa: D102
                   tether_length_ft: float) -> np.ndarray:
        if isinstance(law, TaperedRateLimit):
            return _action(law.rate_limit_fps(payout_ft, tether_length_ft) / self.rate_max_fps)
        if isinstance(law, LRM):
            return _action(law.r2 / self.rate_max_fps)
        if isinstance(law, NoBrake):
            return self.neutral
        raise ValueError(f"{type(law).__name__} has no rate limit for the rate set-point interface to hold")


@dataclass(frozen=True)
class LawScale:
    """The passive law's parameter ``parameter`` times ``factor**a``: a residual on a designed law.

    ``a = 0`` flies the passive law exactly; ``a = +-1`` multiplies or divides the
    parameter by ``factor``. On the distribution-wide taper with ``parameter="r1"`` the
    policy adapts the taper's deceleration R1 [ft/s^2] while its cap stays.
    """

    parameter: str = "r1"
    """Name of the passive law's field to scale, e.g. ``"r1"`` (R1 of Eqs. 13-14 or the taper's)."""
    factor: float = 4.0
    """Scale of ``a = +1`` [-], in (1, 100]."""
    name: ClassVar[str] = "law_scale"
    size: ClassVar[int] = 1

    def __post_init__(self) -> None:
        if not isinstance(self.parameter, str) or not self.parameter:
            raise ValueError(f"parameter must be the name of a law's field, got {self.parameter!r}")
        check_range("factor", self.factor, 1.0, 100.0, low_open=True)

    @property
    def neutral(self) -> np.ndarray:  # noqa: D102
        return np.array([0.0], dtype=np.float32)

    def check(self, passive: ReelLaw) -> None:  # noqa: D102
        is_dataclass = hasattr(passive, "__dataclass_fields__")
        names = [f.name for f in fields(passive)] if is_dataclass else []  # type: ignore[arg-type]
        if self.parameter not in names or not isinstance(getattr(passive, self.parameter), float):
            raise ValueError(f"LawScale.parameter {self.parameter!r} must be a number field of the passive law "
                             f"{type(passive).__name__}, one of {names}")

    def command(self, action: np.ndarray) -> float:
        """The scale ``factor**a`` on the passive law's parameter [-]."""
        return self.factor ** float(action[0])

    def coefficients(self, action: np.ndarray, passive: ReelLaw, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        value = getattr(passive, self.parameter) * self.command(action)
        return replace(passive, **{self.parameter: value}).coefficients(tether_length_ft)  # type: ignore[type-var]

    def action_for(self, law: ReelLaw, passive: ReelLaw, payout_ft: float, payout_rate_fps: float,  # noqa: D102
                   tether_length_ft: float) -> np.ndarray:
        same_but_scaled = type(law) is type(passive) and replace(  # type: ignore[type-var]
            law, **{self.parameter: getattr(passive, self.parameter)}
        ) == passive
        if not same_but_scaled:
            raise ValueError(f"the law-scale interface flies only the passive law {passive!r} with another "
                             f"{self.parameter}, not {law!r}")
        ratio = getattr(law, self.parameter) / getattr(passive, self.parameter)
        return np.array([np.clip(math.log(ratio) / math.log(self.factor), -1.0, 1.0)], dtype=np.float32)


INTERFACES: dict[str, type] = {cls.name: cls for cls in (BrakeForce, RateSetpoint, LawScale)}
"""The interfaces by name (:func:`interface_from_spec`)."""


def interface_from_spec(spec: str | dict | BrakeInterface) -> BrakeInterface:
    """An interface from an object, a name (``"brake_force"``) or ``{"name": ..., **arguments}``.

    The name and dict forms let YAML and JSON configurations (training hyperparameters,
    ``--env-kwargs``) pick an interface; they are parsed here once, at construction.
    """
    if isinstance(spec, BrakeInterface):
        return spec
    if isinstance(spec, str):
        spec = {"name": spec}
    if isinstance(spec, dict):
        args = dict(spec)
        name = args.pop("name", None)
        if name not in INTERFACES:
            raise ValueError(f"interface name must be one of {sorted(INTERFACES)}, got {name!r}")
        try:
            return INTERFACES[name](**args)
        except TypeError as err:
            raise ValueError(f"interface {name!r}: {err}") from None
    raise ValueError(f"interface must be a BrakeInterface, a name in {sorted(INTERFACES)} or a dict, got {spec!r}")


def interface_spec(interface: BrakeInterface) -> dict:
    """The JSON-ready ``{"name": ..., **arguments}`` of an interface (inverse of :func:`interface_from_spec`)."""
    return {"name": interface.name, **{f.name: getattr(interface, f.name) for f in fields(interface)}}  # type: ignore[arg-type]
