"""Reel resistance laws F_r (Eqs. 13-14 and the package's own), evaluated at every physics step.

Every law is a case of one brake characteristic that the compiled kernel evaluates::

    F_r(s, s_dot) = F_const + F_command + F_profile(s)
                    + G_len * max(0, s - s_start)                   # LLM, Eq. 14
                    + G_rate * max(0, s_dot - v_ref(s))**2           # LRM, Eq. 13
    v_ref(s) = min(v_cap, sqrt(2 a_ref (L - s) + v_end**2), sqrt(V2_profile(s)))

with ``s`` the line paid out and ``s_dot`` its rate. ``F_profile`` and ``V2_profile`` (a
force and a squared rate limit) are piecewise linear between :data:`PROFILE_KNOTS` knots
evenly spaced from ``s = 0`` to the full length ``L``; zero and infinite for every law but
:class:`ProfileBrake`. A squared rate limit linear in ``s`` is a constant deceleration, so
the taper's ``v_ref`` is exact between knots. The brake is friction: the kernel
applies at most ``F_r`` against pay-out and never rewinds the reel (a stopped reel stays
stopped while the line tension is below ``F_r``). ``F_r`` never decreases with ``s_dot``,
which lets the kernel solve the reel speed implicitly within each step.

A law turns itself into the kernel's coefficient vector with :meth:`ReelLaw.coefficients`
(SI) and evaluates itself in the paper's units with :meth:`ReelLaw.force_lbf`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from .params import check_range
from .units import FOOT_M, lbf_per_fps2_to_si, lbf_per_ft_to_n_per_m, lbf_to_n

# Indices of the kernel's brake coefficient vector (SI units).
B_CONST = 0  #: constant force [N]
B_LEN_GAIN = 1  #: length gain G_len [N/m]
B_LEN_START = 2  #: length threshold s_start [m]
B_RATE_GAIN = 3  #: quadratic rate gain G_rate [N/(m/s)^2]
B_RATE_CAP = 4  #: rate threshold v_cap [m/s]
B_RATE_DECEL = 5  #: taper deceleration a_ref [m/s^2] (inf: no taper)
B_RATE_END = 6  #: taper final rate v_end [m/s]
B_COMMAND = 7  #: commanded force, set by a brake interface between kernel calls [N]
PROFILE_KNOTS = 9
"""Knots of a brake profile, evenly spaced over the line from no pay-out to full length."""
B_FORCE_PROFILE = 8  #: first of the profile's forces at the knots [N]
B_RATE2_PROFILE = B_FORCE_PROFILE + PROFILE_KNOTS  #: first of its squared rate limits at the knots [(m/s)^2]; inf: none
N_BRAKE = B_RATE2_PROFILE + PROFILE_KNOTS

CLUTCH_GAIN = 1697.26
"""Quadratic gain of a rate-limiting clutch [lbf/(ft/s)^2]: the paper's LRM R1 (Eq. 13).

The LRM's default R1, and the clutch of every law and interface that limits the rate."""
BASE_FORCE_LBF = 1.0
"""The paper's ``+ 1`` of Eqs. 13-14 [lbf]; applied below the thresholds too, so the laws are continuous."""


def zero_coefficients() -> np.ndarray:
    """A brake coefficient vector with no resistance (and no taper)."""
    b = np.zeros(N_BRAKE)
    b[B_RATE_DECEL] = np.inf
    b[B_RATE_CAP] = np.inf
    b[B_RATE2_PROFILE : B_RATE2_PROFILE + PROFILE_KNOTS] = np.inf
    return b


class ReelLaw:
    """Base class of the reel resistance laws."""

    name: ClassVar[str] = "law"

    def coefficients(self, tether_length_ft: float) -> np.ndarray:
        """The kernel's brake coefficient vector (SI), see the module docstring."""
        raise NotImplementedError

    def force_lbf(self, payout_ft: float, payout_rate_fps: float, tether_length_ft: float = 1000.0) -> float:
        """Resistance force F_r [lbf] at pay-out ``s`` [ft] and rate ``s_dot`` [ft/s]."""
        from .physics.reel import brake_force  # the kernel's own characteristic

        f = brake_force(self.coefficients(tether_length_ft), payout_ft * FOOT_M, payout_rate_fps * FOOT_M,
                        tether_length_ft * FOOT_M)
        return float(f / lbf_to_n(1.0))

    @property
    def design_parameters(self) -> tuple[float, ...]:
        """The law's design parameters (R1, R2) in the paper's units; empty if none."""
        return ()

    def with_design_parameters(self, *values: float) -> ReelLaw:
        """A copy with new design parameters (for Nelder-Mead design)."""
        raise TypeError(f"{type(self).__name__} has no design parameters")


@dataclass(frozen=True)
class NoBrake(ReelLaw):
    """No reel resistance: the paper's nominal case."""

    name: ClassVar[str] = "none"

    def coefficients(self, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        return zero_coefficients()


@dataclass(frozen=True)
class LRM(ReelLaw):
    """Resistance on pay-out rate (a centrifugal clutch), Eq. 13.

    ``F_r = R1 (s_dot - R2)^2 + 1`` [lbf] for ``s_dot >= R2`` [ft/s], else 1 lbf.
    """

    r1: float = CLUTCH_GAIN
    """Quadratic gain R1 [lbf/(ft/s)^2]."""
    r2: float = 42.62
    """Rate threshold R2 [ft/s]."""
    name: ClassVar[str] = "lrm"

    def __post_init__(self) -> None:
        check_range("LRM.r1", self.r1, 0.0, 1e9)
        check_range("LRM.r2", self.r2, 0.0, 1e4)

    def coefficients(self, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        b = zero_coefficients()
        b[B_CONST] = lbf_to_n(BASE_FORCE_LBF)
        b[B_RATE_GAIN] = lbf_per_fps2_to_si(self.r1)
        b[B_RATE_CAP] = self.r2 * FOOT_M
        return b

    @property
    def design_parameters(self) -> tuple[float, float]:  # noqa: D102
        return (self.r1, self.r2)

    def with_design_parameters(self, *values: float) -> LRM:  # noqa: D102
        return replace(self, r1=float(values[0]), r2=float(values[1]))


@dataclass(frozen=True)
class LLM(ReelLaw):
    """Resistance on pay-out length (a threaded shaft and a spring), Eq. 14.

    ``F_r = R1 (s - R2) + 1`` [lbf] for ``s >= R2`` [ft], else 1 lbf.
    """

    r1: float = 0.2511
    """Spring gain R1 [lbf/ft]."""
    r2: float = 314.83
    """Length threshold R2 [ft]."""
    name: ClassVar[str] = "llm"

    def __post_init__(self) -> None:
        check_range("LLM.r1", self.r1, 0.0, 1e7)
        check_range("LLM.r2", self.r2, -1e5, 1e5)

    def coefficients(self, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        b = zero_coefficients()
        b[B_CONST] = lbf_to_n(BASE_FORCE_LBF)
        b[B_LEN_GAIN] = lbf_per_ft_to_n_per_m(self.r1)
        b[B_LEN_START] = self.r2 * FOOT_M
        return b

    @property
    def design_parameters(self) -> tuple[float, float]:  # noqa: D102
        return (self.r1, self.r2)

    def with_design_parameters(self, *values: float) -> LLM:  # noqa: D102
        return replace(self, r1=float(values[0]), r2=float(values[1]))


@dataclass(frozen=True)
class TaperedRateLimit(ReelLaw):
    """A pay-out rate limit that tapers towards full length, held by a stiff clutch (the package's own).

    ``s_dot <= v_ref(s) = min(R2, sqrt(2 R1 (L - s) + v_end^2))``: the line pays out freely
    up to the cap R2, then the allowed rate falls along a constant deceleration R1, so the
    reel reaches full length at ``v_end``. The clutch is the LRM's: ``F_r = G (s_dot -
    v_ref)^2 + 1`` [lbf] above the limit, with the LRM's gain G, so a rate above the limit
    meets a force that grows within one physics step. An LLM spring may act beside the
    clutch (:meth:`with_spring`): the hybrid of the two passive devices.
    """

    r1: float = 60.0
    """Design deceleration R1 of the taper [ft/s^2]."""
    r2: float = 250.0
    """Rate cap R2 [ft/s]."""
    end_rate_fps: float = 1.0
    """Rate v_end allowed at full length [ft/s]: small, so the reel locks almost at rest."""
    clutch_gain: float = CLUTCH_GAIN
    """Quadratic gain G of the clutch [lbf/(ft/s)^2] (the paper's LRM R1)."""
    spring_gain_lbf_ft: float = 0.0
    """Gain of an LLM spring acting beside the clutch [lbf/ft] (0: none), Eq. 14's R1."""
    spring_start_ft: float = 0.0
    """Length where that spring starts [ft], Eq. 14's R2."""
    name: ClassVar[str] = "taper"

    def __post_init__(self) -> None:
        check_range("TaperedRateLimit.r1", self.r1, 0.0, 1e6, low_open=True)
        check_range("TaperedRateLimit.r2", self.r2, 0.0, 1e4)
        check_range("TaperedRateLimit.end_rate_fps", self.end_rate_fps, 0.0, 1e4)
        check_range("TaperedRateLimit.clutch_gain", self.clutch_gain, 0.0, 1e9, low_open=True)
        check_range("TaperedRateLimit.spring_gain_lbf_ft", self.spring_gain_lbf_ft, 0.0, 1e7)
        check_range("TaperedRateLimit.spring_start_ft", self.spring_start_ft, -1e5, 1e5)

    def coefficients(self, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        b = zero_coefficients()
        b[B_CONST] = lbf_to_n(BASE_FORCE_LBF)
        b[B_RATE_GAIN] = lbf_per_fps2_to_si(self.clutch_gain)
        b[B_RATE_CAP] = self.r2 * FOOT_M
        b[B_RATE_DECEL] = self.r1 * FOOT_M
        b[B_RATE_END] = self.end_rate_fps * FOOT_M
        b[B_LEN_GAIN] = lbf_per_ft_to_n_per_m(self.spring_gain_lbf_ft)
        b[B_LEN_START] = self.spring_start_ft * FOOT_M
        return b

    def with_spring(self, llm: LLM) -> TaperedRateLimit:
        """A copy with an LLM's spring beside the clutch: ``F_r += R1_llm max(0, s - R2_llm)``."""
        return replace(self, spring_gain_lbf_ft=llm.r1, spring_start_ft=llm.r2)

    def rate_limit_fps(self, payout_ft: float, tether_length_ft: float = 1000.0) -> float:
        """The allowed pay-out rate v_ref(s) [ft/s] at pay-out ``s`` [ft]."""
        remaining = max(tether_length_ft - payout_ft, 0.0)
        return min(self.r2, math.sqrt(2.0 * self.r1 * remaining + self.end_rate_fps**2))

    @property
    def design_parameters(self) -> tuple[float, float]:  # noqa: D102
        return (self.r1, self.r2)

    def with_design_parameters(self, *values: float) -> TaperedRateLimit:  # noqa: D102
        return replace(self, r1=float(values[0]), r2=float(values[1]))


@dataclass(frozen=True)
class ConstantBrake(ReelLaw):
    """A constant friction brake of ``force_lbf`` [lbf]."""

    force: float = 10.0
    """Brake force [lbf]."""
    name: ClassVar[str] = "constant"

    def __post_init__(self) -> None:
        check_range("ConstantBrake.force", self.force, 0.0, 1e6)

    def coefficients(self, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        b = zero_coefficients()
        b[B_CONST] = lbf_to_n(self.force)
        return b


@dataclass(frozen=True)
class ProfileBrake(ReelLaw):
    """A free-form passive brake: a force and a rate limit, each a profile over the line paid out.

    ``F_r = 1 + F(s) [+ G (s_dot - v(s))^2 above the limit]`` [lbf], with ``F`` piecewise
    linear between its values at the :data:`PROFILE_KNOTS` knots (evenly spaced from no
    pay-out to full length) and the rate limit ``v`` held by the LRM's clutch, its square
    piecewise linear between its knots, so a constant deceleration between two knots is
    exact. The search space of the per-scenario oracle (:mod:`agents.oracle`); not one of
    the paper's laws.
    """

    force_knots_lbf: tuple[float, ...] = (0.0,) * PROFILE_KNOTS
    """Brake force at each knot [lbf], beside the paper's ``+ 1``."""
    rate_knots_fps: tuple[float, ...] | None = None
    """Pay-out rate limit at each knot [ft/s]; None: no rate limit (no clutch)."""
    clutch_gain: float = CLUTCH_GAIN
    """Quadratic gain G of the clutch [lbf/(ft/s)^2] (the paper's LRM R1)."""
    name: ClassVar[str] = "profile"

    def __post_init__(self) -> None:
        for field, knots in (("force_knots_lbf", self.force_knots_lbf), ("rate_knots_fps", self.rate_knots_fps)):
            if knots is None and field == "rate_knots_fps":
                continue
            values = np.asarray(knots, dtype=float)
            if values.shape != (PROFILE_KNOTS,) or not np.all(np.isfinite(values)) or np.any(values < 0.0):
                raise ValueError(f"ProfileBrake.{field} must be {PROFILE_KNOTS} finite numbers >= 0, got {knots!r}")
            object.__setattr__(self, field, tuple(float(v) for v in values))
        check_range("ProfileBrake.clutch_gain", self.clutch_gain, 0.0, 1e9, low_open=True)

    def coefficients(self, tether_length_ft: float) -> np.ndarray:  # noqa: D102
        b = zero_coefficients()
        b[B_CONST] = lbf_to_n(BASE_FORCE_LBF)
        b[B_FORCE_PROFILE : B_FORCE_PROFILE + PROFILE_KNOTS] = [lbf_to_n(f) for f in self.force_knots_lbf]
        if self.rate_knots_fps is not None:
            b[B_RATE_GAIN] = lbf_per_fps2_to_si(self.clutch_gain)
            b[B_RATE2_PROFILE : B_RATE2_PROFILE + PROFILE_KNOTS] = [(v * FOOT_M) ** 2 for v in self.rate_knots_fps]
        return b

    @classmethod
    def from_taper(cls, taper: TaperedRateLimit, tether_length_ft: float = 1000.0) -> ProfileBrake:
        """The profile nearest a taper: its rate limit at the knots (exact where the cap does not act)."""
        knots = np.linspace(0.0, tether_length_ft, PROFILE_KNOTS)
        return cls(rate_knots_fps=tuple(taper.rate_limit_fps(s, tether_length_ft) for s in knots),
                   clutch_gain=taper.clutch_gain)


LAWS: dict[str, type[ReelLaw]] = {
    "none": NoBrake,
    "lrm": LRM,
    "llm": LLM,
    "taper": TaperedRateLimit,
    "constant": ConstantBrake,
    "profile": ProfileBrake,
}


def make_law(law: str | ReelLaw) -> ReelLaw:
    """A law object from a name (``"none"``, ``"lrm"``, ``"llm"`` with the paper's R1, R2, ``"taper"``) or a law."""
    if isinstance(law, ReelLaw):
        return law
    if isinstance(law, str) and law in LAWS:
        return LAWS[law]()
    raise ValueError(f"law must be one of {sorted(LAWS)} or a ReelLaw, got {law!r}")
