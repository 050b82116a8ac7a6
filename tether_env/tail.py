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
from collections.abc import Sequence

import numpy as np

from . import physics as dyn
from .metrics import relative_acceleration_g
from .params import ObjectiveParams, Scenario
from .result import DeploymentResult
from .simulate import (
    NOMINAL_CHUNK_S,
    NOMINAL_MAX_TIME_S,
    Deployment,
    ImpactCache,
    SimulationDivergedError,
    advance_many,
)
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


class TailFlight:
    """A flight to ground impact (or ``max_time_s``) whose settled end takes a coarse line, a piece at a time.

    :meth:`piece` names the next piece, ``(deployment, duration [s], stop at the reel's
    lock)``, or None once the flight is over; whoever drives the flight advances that piece
    (:meth:`~tether_env.simulate.Deployment.advance`, or :func:`~tether_env.simulate.advance_many`
    beside other flights) and reports its outcome to :meth:`advanced`. The pieces:

    1. while the reel has not locked (a no-brake run from release): the fine line to the
       lock, ``lock_piece_s`` at a time;
    2. while the follower has not settled (:func:`settled`): the fine line, :data:`CHECK_S`
       at a time;
    3. then the coarse line (:func:`coarse_line`, :attr:`tail`) to the end, in one piece.

    Since a deployment cut into pieces integrates to the same bits, every way of driving it
    (:meth:`fly` here, :func:`fly_many` over the cores) gives the same flight.
    """

    def __init__(self, sim: Deployment, tail_beads: int, max_time_s: float,
                 objective: ObjectiveParams | None = None, *, lock_piece_s: float = NOMINAL_MAX_TIME_S) -> None:
        self.sim, self.tail_beads, self.max_time_s, self.objective = sim, tail_beads, max_time_s, objective
        self.lock_piece_s = lock_piece_s
        self.tail: Deployment | None = None
        """The coarse line that flies the settled end (None until it takes over, and if it never does)."""
        self.error: SimulationDivergedError | None = None
        """The divergence that ended the flight, if one did."""
        self.done = False
        self._end_s = max_time_s - 0.5 * sim.dt  # the last whole step

    def piece(self) -> tuple[Deployment, float, bool] | None:
        """The next piece to fly, ``(deployment, duration_s, stop_at_lock)``; None once the flight is over."""
        sim = self.sim
        if self.done:
            return None
        if self.tail is not None:
            return self.tail, max(self.max_time_s - self.tail.time_s, 0.0), False
        if sim.impacted or sim.time_s >= self._end_s:
            self.done = True
            return None
        if not sim.locked:
            return sim, min(self.lock_piece_s, self.max_time_s - sim.time_s), True
        if not settled(sim, self.objective):
            return sim, min(CHECK_S, self.max_time_s - sim.time_s), False
        self.tail = coarse_line(sim, self.tail_beads)
        return self.piece()

    def advanced(self, outcome: int | SimulationDivergedError) -> None:
        """Take the outcome of the last piece (a kernel status, or the divergence it raised)."""
        if isinstance(outcome, SimulationDivergedError):
            self.error, self.done = outcome, True
        elif self.tail is not None:
            self.done = True

    def fly(self) -> Deployment | None:
        """Fly the rest here, piece by piece; :attr:`tail`.

        Raises :class:`SimulationDivergedError`, also one that ended a piece flown elsewhere.
        """
        while (piece := self.piece()) is not None:
            deployment, duration_s, stop_at_lock = piece
            self.advanced(deployment.advance(duration_s, stop_at_lock=stop_at_lock))
        if self.error is not None:
            raise self.error
        return self.tail


def fly_many(flights: Sequence[TailFlight]) -> None:
    """Fly every flight to its end, a piece of each in every round, each round one call over the cores."""
    while pieces := [(f, p) for f in flights if (p := f.piece()) is not None]:
        outcomes = advance_many([p[0] for _, p in pieces], [p[1] for _, p in pieces],
                                stop_at_lock=[p[2] for _, p in pieces])
        for (flight, _), outcome in zip(pieces, outcomes, strict=True):
            flight.advanced(outcome)


def fly_tail(
    sim: Deployment, tail_beads: int, max_time_s: float, objective: ObjectiveParams | None = None
) -> Deployment | None:
    """Fly a locked deployment to ground impact (or ``max_time_s`` [s]), the settled rest on a coarse line.

    Returns the coarse line that flew the rest (``sim`` then stops where it settled), or
    None if ``sim`` itself reached the ground or the time limit first.
    """
    if not sim.locked:
        raise ValueError("fly_tail needs a deployment whose reel has locked")
    return TailFlight(sim, tail_beads, max_time_s, objective).fly()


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


def _fly_tails(flights: list[TailFlight]) -> list[SimulationDivergedError | None]:
    fly_many(flights)
    return [f.error for f in flights]


_TAIL_NOMINAL: ImpactCache[tuple[Scenario, int], TailFlight] = ImpactCache(
    start=lambda key: TailFlight(Deployment(key[0], "none"), key[1], NOMINAL_MAX_TIME_S, lock_piece_s=NOMINAL_CHUNK_S),
    finish=lambda flight: flight.fly(),
    finish_many=_fly_tails,
    end=lambda flight: flight.tail if flight.tail is not None else flight.sim,
)


def nominal_tail_flight(scenario: Scenario, tail_beads: int) -> TailFlight | None:
    """The no-brake flight of a scenario with a coarse tail, in progress (started if need be); None once cached.

    A caller may fly any of its pieces (:class:`TailFlight`); :func:`nominal_impact_with_tail_ft`
    finishes it, with the same impact point to the last bit however it was cut.
    """
    return _TAIL_NOMINAL.flight((scenario, tail_beads))


def nominal_impact_with_tail_ft(scenario: Scenario, tail_beads: int) -> tuple[float, float]:
    """Impact point of the lead without a brake [ft], its settled rest flown on a coarse line (cached)."""
    return _TAIL_NOMINAL.impact((scenario, tail_beads))


def nominal_impacts_with_tail_ft(keys: Sequence[tuple[Scenario, int]]) -> None:
    """Finish the no-brake flights with a coarse tail of ``(scenario, tail_beads)`` not yet cached, together.

    Afterwards :func:`nominal_impact_with_tail_ft` of each returns at once with the same value
    to the last bit; a diverging flight is left uncached (its own call raises).
    """
    _TAIL_NOMINAL.impacts(keys)


def clear_tail_cache() -> None:
    """Forget every cached no-brake impact point with a coarse tail, and the flights in progress."""
    _TAIL_NOMINAL.clear()
