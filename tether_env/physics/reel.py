"""The reel: brake characteristic and the implicit reel step with friction (Eqs. 11-14).

``s_ddot = (F_T0 - F_r) r^2 / I_r`` with ``I_r = (m_reel + mu (L - s)) r^2 / 2`` (the
loaded reel), so the radius cancels. The brake is solved backward-Euler in ``s_dot``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..laws import (
    B_COMMAND,
    B_CONST,
    B_FORCE_PROFILE,
    B_LEN_GAIN,
    B_LEN_START,
    B_RATE2_PROFILE,
    B_RATE_CAP,
    B_RATE_DECEL,
    B_RATE_END,
    B_RATE_GAIN,
    PROFILE_KNOTS,
)


@numba.njit(cache=True, inline="always")
def _profile(b: np.ndarray, first: int, s: float, line_length: float) -> float:
    """A profile's value at pay-out ``s``: linear between its knots, evenly spaced over ``[0, L]``."""
    x = min(max(s / line_length, 0.0), 1.0) * (PROFILE_KNOTS - 1)
    k = min(int(x), PROFILE_KNOTS - 2)
    lo, hi = b[first + k], b[first + k + 1]
    if lo == hi:  # a flat piece, and every knot of an unused profile (0 or inf): exact
        return lo
    return lo + (x - k) * (hi - lo)


@numba.njit(cache=True, inline="always")
def _rate_free_force(b: np.ndarray, s: float, line_length: float) -> float:
    """The part of F_r [N] that does not depend on the pay-out rate: constant, command, profile, LLM (Eq. 14)."""
    f = b[B_CONST] + b[B_COMMAND] + _profile(b, B_FORCE_PROFILE, s, line_length)
    if b[B_LEN_GAIN] > 0.0 and s > b[B_LEN_START]:
        f += b[B_LEN_GAIN] * (s - b[B_LEN_START])
    return f


@numba.njit(cache=True)
def brake_force(b: np.ndarray, s: float, rate: float, line_length: float) -> float:
    """Brake characteristic F_r(s, s_dot) [N] (see :mod:`tether_env.laws`)."""
    f = _rate_free_force(b, s, line_length)
    if b[B_RATE_GAIN] > 0.0:
        v_ref = _rate_reference(b, s, line_length)
        if rate > v_ref:
            f += b[B_RATE_GAIN] * (rate - v_ref) ** 2
    return f


@numba.njit(cache=True, inline="always")
def _rate_reference(b: np.ndarray, s: float, line_length: float) -> float:
    v_ref = b[B_RATE_CAP]
    if b[B_RATE_DECEL] < 1e300:
        taper = math.sqrt(2.0 * b[B_RATE_DECEL] * max(line_length - s, 0.0) + b[B_RATE_END] ** 2)
        v_ref = min(v_ref, taper)
    v2 = _profile(b, B_RATE2_PROFILE, s, line_length)
    if v2 < 1e300:
        v_ref = min(v_ref, math.sqrt(max(v2, 0.0)))
    return v_ref


@numba.njit(cache=True)
def solve_reel_rate(
    b: np.ndarray, s: float, rate: float, tension: float, reel_mass: float, dt: float, line_length: float
) -> tuple[float, float]:
    """Backward-Euler reel speed with set-valued friction (Eq. 11).

    Solves ``m_eff (u - rate) / dt = tension - F_r(s, u)`` for ``u >= 0``, with
    ``m_eff = I_r / r^2``; when even ``u = 0`` leaves the brake holding, the reel stops.

    Returns
    -------
    new_rate, applied_brake
        The pay-out rate after the step [m/s] and the friction force applied [N].
    """
    inertia_rate = reel_mass / dt  # m_eff / dt [kg/s]
    drive = tension - _rate_free_force(b, s, line_length)
    u = rate + drive / inertia_rate
    if b[B_RATE_GAIN] > 0.0:
        v_ref = _rate_reference(b, s, line_length)
        if u > v_ref:
            # m (v_ref + w - rate)/dt = drive - G w^2, w = u - v_ref > 0: stable root.
            c = drive - inertia_rate * (v_ref - rate)
            g = b[B_RATE_GAIN]
            w = 2.0 * c / (inertia_rate + math.sqrt(inertia_rate * inertia_rate + 4.0 * g * c))
            u = v_ref + w
    if u < 0.0:
        u = 0.0
    applied = tension - inertia_rate * (u - rate)
    return u, applied
