"""Run a deployment: the stepping simulator, its time history and :func:`simulate`."""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from typing import Any, Generic, Literal, TypeVar

import numba
import numpy as np
from numba import typed

from . import physics as dyn
from .laws import ReelLaw, make_law
from .metrics import compute_metrics
from .params import ObjectiveParams, Scenario, check_range
from .result import DeploymentResult
from .units import FOOT_M, POUND_FORCE_N, STANDARD_GRAVITY_M_S2

RECORD_SPAN_S = 60.0
"""Flight time the record buffers hold from the start [s]: a fall from the paper's 25,000 ft
takes 43-46 s over the randomised ranges, so a flight to the ground seldom grows them (each
growth copies every record so far, 5 % of an episode's time at 100 beads when they started
at 1024 rows). Untouched rows cost no memory: NumPy's zeros come from the system lazily."""
RECORD_START_MAX_BYTES = 2**27
"""Most bytes the element-tension records take to start with (a fine record interval on a
fine line starts smaller and grows as it fills)."""


class SimulationDivergedError(RuntimeError):
    """The simulation left the physical range (non-finite state, absurd speed or strain)."""


class Deployment:
    """One deployment in progress: the compiled kernel's state, stepped from Python.

    Parameters
    ----------
    scenario : Scenario, optional
        The paper's case by default.
    law : str or ReelLaw
        ``"none"``, ``"lrm"``, ``"llm"`` (the paper's R1, R2) or a law object.
    step_scale : float
        Fraction (0, 1] of the stable physics step (see :func:`tether_env.physics.stable_step`).
        The step itself is the simulator's to choose.
    record_interval_s : float
        Interval between records of the time history [s]; a whole number of steps.
    lead_prescribed : bool
        Move the lead at its initial velocity whatever the forces (validation set-ups).
    start : {"release", "deployed"}
        ``"release"``: every bead on the reel at release (:meth:`reset` with no state).
        ``"deployed"``: a fully deployed line with the reel locked, from ``positions_m``
        and ``velocities_m_s``; with no pay-out the stable step is longer.
    positions_m, velocities_m_s : (n_beads + 2, 3) arrays, optional
        Node states of a deployed start [m, m/s] (kernel frame, z down).
    """

    def __init__(
        self,
        scenario: Scenario | None = None,
        law: str | ReelLaw = "none",
        *,
        step_scale: float = 1.0,
        record_interval_s: float = 0.005,
        lead_prescribed: bool = False,
        start: Literal["release", "deployed"] = "release",
        positions_m: np.ndarray | None = None,
        velocities_m_s: np.ndarray | None = None,
    ) -> None:
        if start not in ("release", "deployed"):
            raise ValueError(f"start must be 'release' or 'deployed', got {start!r}")
        if start == "deployed" and (positions_m is None or velocities_m_s is None):
            raise ValueError("start='deployed' needs positions_m and velocities_m_s")
        self.start = start
        self._initial_nodes = (positions_m, velocities_m_s)
        self.scenario = scenario if scenario is not None else Scenario()
        if not isinstance(self.scenario, Scenario):
            raise ValueError(f"scenario must be a Scenario, got {scenario!r}")
        self.law = make_law(law)
        check_range("record_interval_s", record_interval_s, 0.0, 10.0, low_open=True)
        self.dt, self.steps_per_record = dyn.physics_step(
            self.scenario, record_interval_s, step_scale, pay_out=start == "release"
        )
        self.record_interval_s = record_interval_s
        self.lead_prescribed = bool(lead_prescribed)
        self.params = dyn.pack(self.scenario, self.dt, lead_prescribed=self.lead_prescribed)
        self.brake = self.law.coefficients(self.scenario.tether.length_ft)
        self.n_nodes = self.scenario.n_beads + 2
        _, _, self._atm_density, self._atm_sound = dyn.ATMOSPHERE
        self._cd_mach = np.asarray(self.scenario.lead.cd_mach, dtype=float)
        self._cd = np.asarray(self.scenario.lead.cd, dtype=float)
        self.reset(positions_m, velocities_m_s)

    # -- state -------------------------------------------------------------------------
    def reset(self, positions_m: np.ndarray | None = None, velocities_m_s: np.ndarray | None = None) -> None:
        """Start again: at release, or from a fully deployed line at given node states.

        Parameters
        ----------
        positions_m, velocities_m_s : (n_beads + 2, 3) arrays, optional
            Node positions [m] and velocities [m/s] of a fully deployed line (reel locked),
            kernel frame (z down), node 0 the lead. Without them: the release state, or
            with ``start="deployed"`` the node states given to the constructor.
        """
        if (positions_m is None) != (velocities_m_s is None):
            raise ValueError("positions_m and velocities_m_s must be given together")
        if positions_m is None and self.start == "deployed":
            positions_m, velocities_m_s = self._initial_nodes
        if positions_m is None or velocities_m_s is None:
            self.pos, self.vel, self.sc = dyn.release_state(self.scenario, self.params)
        else:
            self.pos, self.vel, self.sc = dyn.deployed_state(self.scenario, self.params, positions_m, velocities_m_s)
        self.brake = self.law.coefficients(self.scenario.tether.length_ft)
        span_rows = math.ceil(RECORD_SPAN_S / (self.dt * self.steps_per_record)) + 1
        rows = min(span_rows, max(1024, RECORD_START_MAX_BYTES // (8 * (self.n_nodes - 1))))
        self._rec = np.zeros((rows, dyn.N_RECORD))
        self._rec_tension = np.zeros((rows, self.n_nodes - 1))
        self._n_rec = 0
        self._write_initial_record()

    def _write_initial_record(self) -> None:
        self._rec[0, dyn.R_TIME] = self.sc[dyn.S_TIME]
        self._rec[0, dyn.R_LEAD_POS : dyn.R_LEAD_POS + 3] = self.pos[0]
        self._rec[0, dyn.R_LEAD_VEL : dyn.R_LEAD_VEL + 3] = self.vel[0]
        self._rec[0, dyn.R_FOLLOWER_POS : dyn.R_FOLLOWER_POS + 3] = self.pos[-1]
        self._rec[0, dyn.R_FOLLOWER_VEL : dyn.R_FOLLOWER_VEL + 3] = self.vel[-1]
        self._rec[0, dyn.R_PAYOUT] = self.sc[dyn.S_PAYOUT]
        self._rec[0, dyn.R_FIRST] = self.sc[dyn.S_FIRST]
        self._rec[0, dyn.R_LEAD_MASS] = self.sc[dyn.S_LEAD_MASS]
        self._n_rec = 1

    @property
    def time_s(self) -> float:
        """Time since release [s]."""
        return float(self.sc[dyn.S_TIME])

    @property
    def impacted(self) -> bool:
        """True once the lead has reached the ground."""
        return bool(self.sc[dyn.S_IMPACT] > 0.5)

    @property
    def locked(self) -> bool:
        """True once the reel has stopped at full length."""
        return bool(self.sc[dyn.S_LOCKED] > 0.5)

    def node_positions_m(self) -> np.ndarray:
        """Node positions [m] (kernel frame, z down); beads on the reel sit at the lead."""
        out = self.pos.copy()
        first = int(self.sc[dyn.S_FIRST])
        out[1:first] = self.pos[0]
        return out

    def node_masses_kg(self) -> np.ndarray:
        """Node masses [kg]; beads still on the reel have zero."""
        return dyn.node_masses(self.params, self.sc, self.n_nodes)

    def set_brake(self, coefficients: np.ndarray) -> None:
        """Hold new brake coefficients (SI, :mod:`tether_env.laws`) from the next physics step on.

        The one way to command the reel from outside (:mod:`tether_env.interfaces` makes the
        vector from an action); the law given at construction acts until the first call.
        """
        b = np.asarray(coefficients, dtype=float)
        if b.shape != self.brake.shape or np.isnan(b).any():
            raise ValueError(f"coefficients must be {self.brake.shape[0]} numbers without NaN, got {b!r}")
        self.brake[:] = b

    # -- stepping -------------------------------------------------------------------------
    def advance(self, duration_s: float, *, stop_at_lock: bool = False) -> int:
        """Integrate for ``duration_s`` [s] (whole physics steps) or until impact.

        Returns the kernel status (``tether_env.physics.STATUS_*``). Raises
        :class:`SimulationDivergedError` if the state leaves the physical range.
        """
        n_steps = self._steps_in(duration_s)
        status = dyn.STATUS_TIME
        while n_steps > 0 and not self.impacted:
            before = int(self.sc[dyn.S_STEPS])
            status, self._n_rec = self._integrate(n_steps, stop_at_lock)
            n_steps -= int(self.sc[dyn.S_STEPS]) - before
            if not self._goes_on(status):
                break
        return int(status)

    def _integrate(self, n_steps: int, stop_at_lock: bool) -> tuple[int, int]:
        """One kernel call of up to ``n_steps`` steps: its status and the records written."""
        return dyn.integrate(
            self.pos, self.vel, self.sc, self.params, self.brake, self._cd_mach, self._cd,
            self._atm_density, self._atm_sound, n_steps, self.steps_per_record,
            self._rec, self._rec_tension, self._n_rec, stop_at_lock,
        )

    def _steps_in(self, duration_s: float) -> int:
        check_range("duration_s", duration_s, 0.0, 1e5)
        return round(duration_s / self.dt)

    def _goes_on(self, status: int) -> bool:
        """After a kernel call: grow a full record buffer, raise on divergence; whether to call again."""
        if status == dyn.STATUS_FULL:
            self._grow()
            return True
        if status == dyn.STATUS_DIVERGED:
            raise SimulationDivergedError(
                f"the simulation diverged at t = {self.time_s:.4f} s (non-finite state, speed above "
                f"{self.params[dyn.P_MAX_SPEED]:g} m/s or strain above {self.params[dyn.P_MAX_STRAIN]:g}); "
                f"physics step {self.dt:.3e} s, scenario {self.scenario}"
            )
        return status == dyn.STATUS_TIME

    def _grow(self) -> None:
        self._rec = np.concatenate([self._rec, np.zeros_like(self._rec)])
        self._rec_tension = np.concatenate([self._rec_tension, np.zeros_like(self._rec_tension)])

    def run_to_impact(self, max_time_s: float = 300.0) -> None:
        """Integrate until the lead reaches the ground; error if it has not by ``max_time_s`` [s]."""
        self.advance(max(max_time_s - self.time_s, 0.0))
        if not self.impacted:
            raise RuntimeError(f"the lead had not reached the ground after {max_time_s} s")

    # -- results ------------------------------------------------------------------------
    def result(self) -> DeploymentResult:
        """The time history so far, in the paper's units (metrics empty: see :func:`simulate`)."""
        r = self._rec[: self._n_rec]
        ft = 1.0 / FOOT_M
        lbf = 1.0 / POUND_FORCE_N
        g = 1.0 / STANDARD_GRAVITY_M_S2
        ftlbf = ft * lbf
        sc = self.sc
        return DeploymentResult(
            scenario=self.scenario,
            law=self.law,
            dt_s=self.dt,
            time_s=r[:, dyn.R_TIME].copy(),
            lead_position_ft=r[:, dyn.R_LEAD_POS : dyn.R_LEAD_POS + 3] * ft,
            lead_velocity_fps=r[:, dyn.R_LEAD_VEL : dyn.R_LEAD_VEL + 3] * ft,
            follower_position_ft=r[:, dyn.R_FOLLOWER_POS : dyn.R_FOLLOWER_POS + 3] * ft,
            follower_velocity_fps=r[:, dyn.R_FOLLOWER_VEL : dyn.R_FOLLOWER_VEL + 3] * ft,
            payout_ft=r[:, dyn.R_PAYOUT] * ft,
            payout_rate_fps=r[:, dyn.R_RATE] * ft,
            brake_force_lbf=r[:, dyn.R_BRAKE_FORCE] * lbf,
            reel_tension_lbf=r[:, dyn.R_REEL_TENSION] * lbf,
            element_tension_lbf=self._rec_tension[: self._n_rec] * lbf,
            interval_max_tension_lbf=r[:, dyn.R_MAX_TENSION] * lbf,
            interval_max_tension_element=r[:, dyn.R_MAX_TENSION_ELEMENT].astype(int),
            follower_accel_g=r[:, dyn.R_ACCEL] * g,
            follower_accel_mean_g=r[:, dyn.R_ACCEL_MEAN] * g,
            follower_accel_max_g=r[:, dyn.R_ACCEL_MAX] * g,
            work_drag_ft_lbf=r[:, dyn.R_W_DRAG] * ftlbf,
            work_damping_ft_lbf=r[:, dyn.R_W_DAMP] * ftlbf,
            work_brake_ft_lbf=r[:, dyn.R_W_BRAKE] * ftlbf,
            work_reel_stop_ft_lbf=r[:, dyn.R_W_STOP] * ftlbf,
            released_beads=(self.n_nodes - 1 - r[:, dyn.R_FIRST]).astype(int),
            snatch_time_s=float(sc[dyn.S_SNATCH_TIME]),
            impact_time_s=float(sc[dyn.S_IMPACT_TIME]),
            impact_point_ft=(float(sc[dyn.S_IMPACT_X] * ft), float(sc[dyn.S_IMPACT_Y] * ft)),
            max_tension_flight_lbf=float(sc[dyn.S_MAX_TENSION] * lbf),
            max_tension_flight_element=int(sc[dyn.S_MAX_TENSION_ELEMENT]),
            max_tension_flight_time_s=float(sc[dyn.S_MAX_TENSION_TIME]),
            max_follower_accel_flight_g=float(sc[dyn.S_MAX_ACCEL] * g),
            max_payout_rate_fps=float(sc[dyn.S_MAX_RATE] * ft),
        )


def advance_many(
    deployments: Sequence[Deployment], durations_s: Sequence[float], *, stop_at_lock: bool | Sequence[bool] = False
) -> list[int | SimulationDivergedError]:
    """:meth:`Deployment.advance` for many deployments, their physics in one compiled call per round.

    Each deployment is integrated exactly as by its own :meth:`~Deployment.advance`, to the
    last bit (:func:`tether_env.physics.integrate_many` runs the same compiled kernel on
    each, spread over the cores). A round ends when every run has returned; a run whose
    record buffer filled is grown and goes on in the next round. The runs are handed to the
    cores one at a time, so that a long flight does not hold up a core's share of short ones.

    ``stop_at_lock``: one flag for all, or one per deployment.

    Returns
    -------
    list
        Per deployment, the kernel status, or the :class:`SimulationDivergedError` it raised.
    """
    if len(durations_s) != len(deployments):
        raise ValueError(
            f"durations_s must hold one duration per deployment ({len(deployments)}), got {len(durations_s)}"
        )
    stops = [bool(stop_at_lock)] * len(deployments) if isinstance(stop_at_lock, bool) else list(stop_at_lock)
    if len(stops) != len(deployments):
        raise ValueError(f"stop_at_lock must be one flag or one per deployment ({len(deployments)}), got {len(stops)}")
    remaining = [d._steps_in(t) for d, t in zip(deployments, durations_s, strict=True)]
    outcome: list[int | SimulationDivergedError] = [dyn.STATUS_TIME] * len(deployments)
    active = [i for i, d in enumerate(deployments) if remaining[i] > 0 and not d.impacted]
    while active:
        runs = [deployments[i] for i in active]
        before = [int(d.sc[dyn.S_STEPS]) for d in runs]
        n_rec = np.array([d._n_rec for d in runs], dtype=np.int64)
        status = np.zeros(len(runs), dtype=np.int64)
        if len(runs) == 1:  # the same kernel without waking the thread pool
            status[0], n_rec[0] = runs[0]._integrate(remaining[active[0]], stops[active[0]])
        else:
            with numba.parallel_chunksize(1):
                dyn.integrate_many(  # type: ignore[call-arg]
                    *(typed.List([getattr(d, name) for d in runs]) for name in ("pos", "vel", "sc", "params", "brake")),
                    typed.List([d._cd_mach for d in runs]), typed.List([d._cd for d in runs]),
                    runs[0]._atm_density, runs[0]._atm_sound,
                    np.array([remaining[i] for i in active], dtype=np.int64),
                    np.array([d.steps_per_record for d in runs], dtype=np.int64),
                    typed.List([d._rec for d in runs]), typed.List([d._rec_tension for d in runs]),
                    n_rec, np.array([stops[i] for i in active]), status,
                )
        still = []
        for k, (i, d) in enumerate(zip(active, runs, strict=True)):
            d._n_rec = int(n_rec[k])
            remaining[i] -= int(d.sc[dyn.S_STEPS]) - before[k]
            outcome[i] = int(status[k])
            try:
                if d._goes_on(int(status[k])) and remaining[i] > 0 and not d.impacted:
                    still.append(i)
            except SimulationDivergedError as error:
                outcome[i] = error
        active = still
    return outcome


NOMINAL_CACHE_SIZE = 256
"""Nominal impact points kept (the most recent scenarios), and nominal flights kept in progress."""
NOMINAL_MAX_TIME_S = 300.0
"""Flight time within which a nominal flight must reach the ground [s]."""
NOMINAL_CHUNK_S = 1.0
"""Flight time of a no-brake flight [s] flown beside each step of a batch (:func:`tether_env.vector.step_many`)."""

Key = TypeVar("Key", bound=Hashable)
Flight = TypeVar("Flight")


class ImpactCache(Generic[Key, Flight]):
    """Impact points [ft] of no-brake flights by key, and the flights still in progress.

    The most recent :data:`NOMINAL_CACHE_SIZE` of each are kept. A flight is started by
    ``start(key)``; a caller may advance it in pieces; :meth:`impact` finishes it with
    ``finish(flight)`` and :meth:`impacts` finishes several with ``finish_many(flights)``
    (a list of each one's ``SimulationDivergedError`` or None), with the same impact point to
    the last bit however it was cut. ``end(flight)`` is the :class:`Deployment` that reached
    the ground. A diverging flight is dropped, not cached: its own :meth:`impact` raises.
    The full flight (:mod:`tether_env.simulate`) and the flight with a coarse tail
    (:mod:`tether_env.tail`) are two such caches.
    """

    def __init__(self, start: Callable[[Key], Flight], finish: Callable[[Flight], object],
                 finish_many: Callable[[list[Flight]], list[SimulationDivergedError | None]],
                 end: Callable[[Flight], Deployment]) -> None:
        self._start, self._finish, self._finish_many, self._end = start, finish, finish_many, end
        self._impacts: OrderedDict[Key, tuple[float, float]] = OrderedDict()
        self._flying: OrderedDict[Key, Flight] = OrderedDict()

    @staticmethod
    def _keep(cache: OrderedDict, key: Any, value: Any) -> None:
        cache[key] = value
        while len(cache) > NOMINAL_CACHE_SIZE:
            cache.popitem(last=False)

    def flight(self, key: Key) -> Flight | None:
        """The flight of ``key`` in progress, started if need be; None once its impact point is cached."""
        if key in self._impacts:
            return None
        if key not in self._flying:
            self._keep(self._flying, key, self._start(key))
        return self._flying[key]

    def _landed(self, key: Key) -> tuple[float, float]:
        sim = self._end(self._flying.pop(key))
        if not sim.impacted:
            raise RuntimeError(f"the lead had not reached the ground after {NOMINAL_MAX_TIME_S} s")
        self._keep(self._impacts, key, sim.result().impact_point_ft)
        return self._impacts[key]

    def impact(self, key: Key) -> tuple[float, float]:
        """The impact point of ``key``'s flight [ft], flown to the ground if not cached."""
        if key in self._impacts:
            self._impacts.move_to_end(key)
            return self._impacts[key]
        flight = self.flight(key)
        assert flight is not None
        try:
            self._finish(flight)
        except SimulationDivergedError:
            self._flying.pop(key)
            raise
        return self._landed(key)

    def impacts(self, keys: Sequence[Key]) -> None:
        """Finish the flights of the keys not yet cached, in one batch."""
        pending = [(key, f) for key in dict.fromkeys(keys) if (f := self.flight(key)) is not None]
        errors = self._finish_many([f for _, f in pending]) if pending else []
        for (key, _), error in zip(pending, errors, strict=True):
            if error is not None:
                self._flying.pop(key)
            else:
                self._landed(key)

    def clear(self) -> None:
        """Forget every impact point and flight in progress."""
        self._impacts.clear()
        self._flying.clear()


def _fly_nominal(sims: list[Deployment]) -> list[SimulationDivergedError | None]:
    durations = [max(NOMINAL_MAX_TIME_S - sim.time_s, 0.0) for sim in sims]
    return [o if isinstance(o, SimulationDivergedError) else None for o in advance_many(sims, durations)]


_NOMINAL: ImpactCache[tuple[Scenario, float], Deployment] = ImpactCache(
    start=lambda key: Deployment(key[0], "none", step_scale=key[1]),
    finish=lambda sim: sim.advance(max(NOMINAL_MAX_TIME_S - sim.time_s, 0.0)),
    finish_many=_fly_nominal,
    end=lambda sim: sim,
)


def nominal_flight(scenario: Scenario, step_scale: float = 1.0) -> Deployment | None:
    """The no-brake flight of a scenario in progress, started if need be; None once its impact point is cached.

    A caller may advance it by any steps (:func:`advance_many`), then :func:`nominal_impact_ft`
    finishes it: the impact point is the same to the last bit however the flight was cut.
    """
    return _NOMINAL.flight((scenario, step_scale))


def nominal_impact_ft(scenario: Scenario, step_scale: float = 1.0) -> tuple[float, float]:
    """Impact point of the lead without a brake [ft] (cached per scenario)."""
    return _NOMINAL.impact((scenario, step_scale))


def clear_nominal_cache() -> None:
    """Forget every cached nominal impact point and flight in progress (as for a stream of new scenarios)."""
    _NOMINAL.clear()


def nominal_impacts_ft(scenarios: Sequence[Scenario], step_scale: float = 1.0) -> None:
    """Finish the nominal flights of the scenarios not yet cached, in one batch (:func:`advance_many`).

    Afterwards :func:`nominal_impact_ft` of each returns at once, with the same value to the
    last bit. A diverging nominal flight is left uncached (its own call raises).
    """
    _NOMINAL.impacts([(s, step_scale) for s in scenarios])


def simulate(
    law: str | ReelLaw = "none",
    scenario: Scenario | None = None,
    *,
    objective: ObjectiveParams | None = None,
    step_scale: float = 1.0,
    record_interval_s: float = 0.005,
    max_time_s: float = 300.0,
) -> DeploymentResult:
    """Run one deployment from release to the lead's ground impact.

    Parameters
    ----------
    law : str or ReelLaw
        ``"none"``, ``"lrm"``, ``"llm"`` (with the paper's R1, R2) or a law object.
    scenario : Scenario, optional
        The paper's case by default.
    objective : ObjectiveParams, optional
        Thresholds of J and the definition of steady state; the paper's by default.
    step_scale : float
        Fraction (0, 1] of the stable physics step.
    record_interval_s : float
        Interval of the time history [s].
    max_time_s : float
        Error if the lead has not reached the ground by then [s].

    Returns
    -------
    DeploymentResult
        With ``metrics`` (keys :data:`tether_env.metrics.METRIC_KEYS`).
    """
    sim = Deployment(scenario, law, step_scale=step_scale, record_interval_s=record_interval_s)
    sim.run_to_impact(max_time_s)
    result = sim.result()
    nominal = nominal_impact_ft(sim.scenario, step_scale)
    metrics = compute_metrics(result, nominal, objective)
    result.metrics.update(metrics)
    return result


def metrics_json(result: DeploymentResult) -> dict[str, Any]:
    """The metrics as plain JSON-ready values (NaN-free by construction)."""
    out: dict[str, Any] = {}
    for k, v in result.metrics.items():
        if not math.isfinite(v):
            raise ValueError(f"metric {k} is not finite: {v}")
        out[k] = float(v)
    return out
