"""A cheaper end of a flight: once the line is out and the follower has settled, go on with a coarse line.

After the reel locks, often 30 s of a 43 s flight remain, and at 100 beads they cost more
than everything before them (``benchmarks/bench_episode.py``). Once the follower has
settled, the rest of the flight changes no term of J but the miss distance: the time to
steady state and the loads and accelerations of the deployment window are already known.
:func:`fly_tail` flies the locked line at its own count until the follower's relative
acceleration has stayed under the steady-state band for :data:`SETTLED_S`, then goes on to
ground impact with the line resampled onto ``tail_beads`` beads, and returns the fine
flight's result with the coarse tail's impact point and whole-flight maxima.

An approximation, so it is an option (``tail_beads``, off by default in the env and never
used by :func:`tether_env.simulate`), validated against the full computation by
``python -m agents.tail_check``: the flights of both the episode and the no-brake run take the
same tail, so that the coarse line's small drift cancels in the miss distance.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from . import physics as dyn
from .metrics import relative_acceleration_g
from .params import ObjectiveParams, Scenario
from .result import DeploymentResult
from .simulate import NOMINAL_MAX_TIME_S, Deployment
from .units import FOOT_M

SETTLED_S = 2.0
"""How long the relative acceleration must stay under the band before the tail is coarsened [s]."""
CHECK_S = 0.5
"""Flight between two checks of whether the follower has settled [s]."""
DEFAULT_TAIL_BEADS = 10
"""Beads of the coarse tail (miss distances within 0.23 ft of the full flight's on 500 scenarios)."""


def check_tail_beads(tail_beads: int | None) -> int | None:
    """``tail_beads`` (None: no coarse tail), or a ``ValueError`` naming its range."""
    if tail_beads is None:
        return None
    if isinstance(tail_beads, bool) or not isinstance(tail_beads, int) or not 2 <= tail_beads <= 2000:
        raise ValueError(f"tail_beads must be None or an integer in [2, 2000], got {tail_beads!r}")
    return tail_beads


def settled(sim: Deployment, objective: ObjectiveParams | None = None) -> bool:
    """Whether the follower's relative acceleration has stayed under the band for the last :data:`SETTLED_S`."""
    q = objective or ObjectiveParams()
    snatch = sim.sc[dyn.S_SNATCH_TIME]
    if snatch < 0.0 or sim.time_s - snatch < SETTLED_S + q.steady_window_s:
        return False
    rows = sim._n_rec
    tail = max(2, round((SETTLED_S + q.steady_window_s) / sim.record_interval_s) + 1)
    r = sim._rec[max(0, rows - tail) : rows]
    relative = r[:, dyn.R_FOLLOWER_VEL : dyn.R_FOLLOWER_VEL + 3] - r[:, dyn.R_LEAD_VEL : dyn.R_LEAD_VEL + 3]
    _, accel = relative_acceleration_g(r[:, dyn.R_TIME], relative / FOOT_M, q.steady_window_s)
    return bool(accel.size) and float(accel.max()) < q.steady_band_g


def coarse_line(sim: Deployment, tail_beads: int) -> Deployment:
    """A deployed line of ``tail_beads`` beads in the state of ``sim``'s locked line.

    Node positions and velocities are interpolated along the line (every element of a locked
    line has the same unstretched length); the lead keeps the mass the line does not carry,
    so that the total mass stays the same. Starts at ``sim``'s time.
    """
    n_old = sim.scenario.n_beads
    along_old = np.linspace(0.0, 1.0, n_old + 2)
    along_new = np.linspace(0.0, 1.0, tail_beads + 2)
    pos = np.stack([np.interp(along_new, along_old, sim.pos[:, k]) for k in range(3)], axis=1)
    vel = np.stack([np.interp(along_new, along_old, sim.vel[:, k]) for k in range(3)], axis=1)
    scenario = sim.scenario.replace(n_beads=tail_beads)
    tail = Deployment(
        scenario, "none", record_interval_s=sim.record_interval_s, start="deployed", positions_m=pos, velocities_m_s=vel
    )
    total = float(sim.node_masses_kg().sum())
    tail.sc[dyn.S_LEAD_MASS] += total - float(tail.node_masses_kg().sum())
    tail.sc[dyn.S_TIME] = sim.time_s
    tail.sc[dyn.S_SNATCH_TIME] = sim.sc[dyn.S_SNATCH_TIME]
    tail._rec[0, dyn.R_TIME] = sim.time_s
    return tail


def fly_tail(
    sim: Deployment, tail_beads: int, max_time_s: float, objective: ObjectiveParams | None = None
) -> Deployment | None:
    """Fly a locked deployment to ground impact (or ``max_time_s`` [s]), the settled rest on a coarse line.

    Returns the coarse line that flew the rest (``sim`` then stops where it settled), or
    None if ``sim`` itself reached the ground or the time limit first.
    """
    if not sim.locked:
        raise ValueError("fly_tail needs a deployment whose reel has locked")
    end_s = max_time_s - 0.5 * sim.dt  # the last whole step
    while not sim.impacted and sim.time_s < end_s and not settled(sim, objective):
        sim.advance(min(CHECK_S, max_time_s - sim.time_s))
    if sim.impacted or sim.time_s >= end_s:
        return None
    tail = coarse_line(sim, tail_beads)
    tail.advance(max(max_time_s - tail.time_s, 0.0))
    return tail


def tail_result(sim: Deployment, tail: Deployment | None) -> DeploymentResult:
    """``sim.result()``, with the impact and the whole-flight maxima of its coarse tail if it took one."""
    result = sim.result()
    if tail is None:
        return result
    end = tail.result()
    later = end.max_tension_flight_lbf > result.max_tension_flight_lbf
    return dataclasses.replace(
        result,
        impact_time_s=end.impact_time_s,
        impact_point_ft=end.impact_point_ft,
        max_tension_flight_lbf=max(result.max_tension_flight_lbf, end.max_tension_flight_lbf),
        max_tension_flight_element=end.max_tension_flight_element if later else result.max_tension_flight_element,
        max_tension_flight_time_s=end.max_tension_flight_time_s if later else result.max_tension_flight_time_s,
        max_follower_accel_flight_g=max(result.max_follower_accel_flight_g, end.max_follower_accel_flight_g),
    )


@functools.lru_cache(maxsize=256)
def nominal_impact_with_tail_ft(scenario: Scenario, tail_beads: int) -> tuple[float, float]:
    """Impact point of the lead without a brake [ft], its settled rest flown on a coarse line (cached)."""
    sim = Deployment(scenario, "none")
    sim.advance(NOMINAL_MAX_TIME_S, stop_at_lock=True)
    tail = fly_tail(sim, tail_beads, NOMINAL_MAX_TIME_S) if sim.locked and not sim.impacted else None
    end = tail if tail is not None else sim
    if not end.impacted:
        raise RuntimeError(f"the lead had not reached the ground after {NOMINAL_MAX_TIME_S} s")
    return end.result().impact_point_ft
