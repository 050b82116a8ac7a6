"""TetherReel-v1: the reel brake of a tether deployment as a Gymnasium environment.

## Description
A lead projectile and a follower fall from 25,000 ft, joined by a 1000 ft tether that
unreels from a braked reel on the lead (the paper's bead-chain model,
:mod:`tether_env.physics`). At full length the line snatches. The agent is the reel
brake: every control interval (0.1 s by default) it sends a brake command, held while
the physics runs at its own step inside one compiled call. A *brake interface*
(:mod:`tether_env.interfaces`) says how the command reaches the reel; a *passive law*
acts at every physics step beside it.

The *design point* is the paper's scenario: drop speed 500 ft/s, mass ratio 1 %, drag
ratio 2, tether stiffness EA 62,500 lbf. The registered ids:

| id                             | interface                          | passive law          | scenarios      |
|--------------------------------|------------------------------------|----------------------|----------------|
| `TetherReel-v1`                | brake force                        | none                 | design point   |
| `TetherReelRandom-v1`          | brake force                        | none                 | randomised     |
| `TetherReelRate-v1`            | rate set-point                     | none                 | design point   |
| `TetherReelRateRandom-v1`      | rate set-point                     | none                 | randomised     |
| `TetherReelResidual-v1`        | scale on R1 of the passive taper   | `taper:distribution` | design point   |
| `TetherReelResidualRandom-v1`  | scale on R1 of the passive taper   | `taper:distribution` | randomised     |

*Randomised* ids draw drop speed, mass ratio, drag ratio and tether stiffness at every
reset from ``ranges`` (:class:`~tether_env.params.ScenarioRanges`: 400-900 ft/s,
0.5-5 %, 1.25-5 and 0.5-2 times the paper's EA). `taper:distribution` is the tapered
rate limit (:class:`~tether_env.laws.TaperedRateLimit`) designed by Nelder-Mead for the
mean J over the randomised distribution, the strongest fixed law there.

## Action Space
``Box(-1, 1, (1,), float32)``. An action ``a`` is clipped to [-1, 1] and mapped, in one
place (the interface's ``coefficients``), to the brake:

| interface                   | command ``(u = (a + 1) / 2)``                          | default range  | neutral |
|-----------------------------|--------------------------------------------------------|----------------|---------|
| `BrakeForce(force_max_lbf)` | brake force ``u * force_max_lbf`` on the passive law   | 0 to 1000 lbf  | -1      |
| `RateSetpoint(rate_max_fps)`| pay-out rate limit ``u * rate_max_fps`` (stiff clutch) | 0 to 500 ft/s  | +1      |
| `LawScale(parameter, factor)` | the passive law's parameter times ``factor**a``      | R1 / 4 to 4 R1 | 0       |

The *neutral* action (:attr:`TetherReelEnv.neutral_action`) commands nothing beyond the
passive law: with it the env flies the passive law exactly as :func:`tether_env.simulate`
does (for `RateSetpoint`, while the pay-out rate stays below ``rate_max_fps``). The
rate set-point's clutch resists a rate above the limit with the LRM's gain
(1697.26 lbf/(ft/s)^2, Eq. 13) at every physics step. A NaN or infinite action raises
``ValueError``. A brake force held over a control interval is a coarse brake: flying
the distribution-wide taper's force as a held command needs intervals of a few
milliseconds to come near the passive law.

## Observation Space
``Box(float32)``, each entry a physical quantity over a fixed scale, clipped to the
space's bounds:

| index | observation                                   | scale       | bounds   |
|-------|-----------------------------------------------|-------------|----------|
| 0     | line paid out ``s``                           | 1000 ft     | [0, 2]   |
| 1     | pay-out rate ``s_dot``                        | 300 ft/s    | [0, 20]  |
| 2     | tension of the element at the reel exit       | 1000 lbf    | [0, 100] |
| 3     | lead speed                                    | 1000 ft/s   | [0, 10]  |
| 4     | lead altitude above the ground                | 25,000 ft   | [0, 4]   |
| 5     | time since separation                         | 30 s        | [0, 100] |

With ``observation="privileged"`` four more entries give the scenario: drop speed
(1000 ft/s), mass ratio (0.05), drag ratio (5) and tether stiffness (62,500 lbf),
bounds [0, 100].

## Rewards
The objective J of Eqs. 15-16 (:func:`tether_env.metrics.objective`) is the sum of four
terms ``C_k exp(k (x_k / x_lim,k - 1))`` of peak follower acceleration, time to steady
state, peak tether load and miss distance; lower is better. Each step pays minus the
change of each term's running value, the value the term would have if the episode's
record ended now:

- acceleration and load: the largest so far;
- time to steady state: ``t + (L - s) / undeployed_rate_fps`` (the definition of an
  unfinished deployment, :attr:`~tether_env.params.ObjectiveParams.undeployed_rate_fps`);
- miss distance: 0 until the lead's impact.

At the last step each term takes the episode's final value (:func:`tether_env.simulate`'s
metrics), so the undiscounted return is exactly ``-J + J_0`` with the constant
``J_0 = C_1 e^-k + C_2 exp(k (L / undeployed_rate_fps / t_lim - 1)) + C_3 e^-k + C_4 e^-k``
(0.2091 with the paper's constants), :attr:`TetherReelEnv.initial_objective`. ``info``
holds each step's terms (``reward_accel``, ``reward_steady``, ``reward_load``,
``reward_miss``, ``reward_diverged``); the reward is their sum.

## Starting State
Release and separation: both projectiles at the release point with the drop speed,
horizontal, every bead on the reel.

## Episode End
Terminated at the lead's ground impact, whatever the control interval. Once the line is
fully out the brake has no more authority, so the step in which the reel locks
integrates the rest of the flight with the full model, and the episode ends there;
nothing is approximated. The final step's ``info["metrics"]`` holds the episode's
metrics with the keys of :func:`tether_env.simulate`. Truncated by flight time, not by
a step count: an episode that has not reached the ground after ``max_flight_time_s``
(300 s; a drop lasts about a minute) ends with ``truncated = True`` and
``info["metrics"] = None``. A diverging simulation terminates with
``info["diverged"] = True``, ``info["metrics"] = None`` and a reward term
``reward_diverged = -DIVERGED_J`` (1e6).

## Arguments
| argument             | default          | meaning                                                            |
|----------------------|------------------|--------------------------------------------------------------------|
| `scenario`           | the design point | base :class:`~tether_env.params.Scenario`                           |
| `randomize`          | False            | draw the four conditions from `ranges` at each reset                |
| `ranges`             | see above        | :class:`~tether_env.params.ScenarioRanges`                          |
| `design_point_fraction` | 0             | with `randomize`, chance in [0, 1] that a reset flies `scenario`   |
| `control_interval_s` | 0.1              | time a command is held [s], in (0, 5], a whole number of physics steps |
| `n_beads`            | 100              | tether beads, integer in [2, 2000] (replaces the scenario's)        |
| `interface`          | `BrakeForce()`   | a :class:`~tether_env.interfaces.BrakeInterface`, its name or dict  |
| `passive_law`        | `"none"`         | law at every physics step: a name, "LAW:NAME", a ``ReelLaw``, a schedule |
| `observation`        | `"sensor"`       | `"sensor"` or `"privileged"`                                        |
| `objective`          | the paper's      | :class:`~tether_env.params.ObjectiveParams`: J's constants          |
| `max_flight_time_s`  | 300              | truncation by flight time [s], in (0, 1e4]                          |
| `tail_beads`         | None             | None, or beads [2, 2000] of the settled end of a flight (`tail`)    |
| `render_mode`        | None             | None, `"rgb_array"` or `"human"`                                    |

A scheduled passive law (``"taper:scheduled"`` or a :class:`~tether_env.schedule.ScheduledLaw`)
sets its parameters from each scenario's conditions at reset: ``env.passive_law`` is the
law of the current episode. It reads the conditions, so it is privileged, whatever the
observation.

Every bad argument raises ``ValueError`` naming it, an unknown one too.
``reset(options={"scenario": s})`` flies scenario ``s`` (its bead count replaced by
``n_beads``) for that episode: evaluation pins its scenarios this way.

## Version History
- v1: one brake interface argument (brake force, rate set-point, law scale) replaces the
  action modes and their scaling arguments; truncation by flight time instead of 2000
  steps; ids for the rate set-point and the residual on the distribution-wide taper.
- v0: initial version.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import physics as dyn
from .design import passive_law_from_spec
from .interfaces import BrakeForce, BrakeInterface, interface_from_spec
from .metrics import DIVERGED_J, compute_metrics, objective_term
from .params import ObjectiveParams, Scenario, ScenarioRanges, check_range
from .schedule import PassiveLaw, law_for
from .simulate import Deployment, SimulationDivergedError, nominal_impact_ft
from .tail import TailFlight, check_tail_beads, nominal_impact_with_tail_ft, tail_result
from .units import FOOT_M, POUND_FORCE_N, STANDARD_GRAVITY_M_S2

SENSOR_SCALES = {
    "payout": 1000.0,  # [ft]
    "payout_rate": 300.0,  # [ft/s]
    "reel_tension": 1000.0,  # [lbf]
    "lead_speed": 1000.0,  # [ft/s]
    "altitude": 25_000.0,  # [ft]
    "time": 30.0,  # [s]
}
"""Scales of the sensor observation (entries 0-5), in the paper's units."""
SENSOR_HIGH = np.array([2.0, 20.0, 100.0, 10.0, 4.0, 100.0])
PRIVILEGED_SCALES = {
    "drop_speed": 1000.0,  # [ft/s]
    "mass_ratio": 0.05,  # [-]
    "drag_ratio": 5.0,  # [-]
    "tether_stiffness": 62_500.0,  # [lbf]
}
"""Scales of the privileged entries (6-9)."""
PRIVILEGED_HIGH = np.full(4, 100.0)
ARGUMENTS = (
    "scenario", "randomize", "ranges", "design_point_fraction", "control_interval_s", "n_beads", "interface",
    "passive_law", "observation", "objective", "max_flight_time_s", "tail_beads", "render_mode",
)
"""The constructor's arguments (see the module docstring's Arguments table)."""
SCENARIO_SAMPLING_ARGUMENTS = ("randomize", "ranges", "design_point_fraction")
"""Arguments that only choose the scenarios of training episodes: evaluation pins its own."""
TERMS = ("accel", "steady", "load", "miss")
"""Names of the objective terms, in the order of Eq. 15."""


class TetherReelEnv(gym.Env[np.ndarray, np.ndarray]):
    """The reel brake of a tether deployment (see the module docstring for the full description)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # noqa: RUF012 (Gymnasium's convention)

    def __init__(
        self,
        scenario: Scenario | None = None,
        *,
        randomize: bool = False,
        ranges: ScenarioRanges | None = None,
        design_point_fraction: float = 0.0,
        control_interval_s: float = 0.1,
        n_beads: int = 100,
        interface: BrakeInterface | str | dict | None = None,
        passive_law: str | PassiveLaw = "none",
        observation: str = "sensor",
        objective: ObjectiveParams | None = None,
        max_flight_time_s: float = 300.0,
        tail_beads: int | None = None,
        render_mode: str | None = None,
        **unknown: Any,
    ) -> None:
        if unknown:  # a ValueError like every other bad argument, not Python's TypeError
            raise ValueError(f"unknown argument(s) {sorted(unknown)} of TetherReelEnv; the arguments are "
                             f"{list(ARGUMENTS)}")
        if scenario is not None and not isinstance(scenario, Scenario):
            raise ValueError(f"scenario must be a Scenario, got {scenario!r}")
        if not isinstance(randomize, bool):
            raise ValueError(f"randomize must be True or False, got {randomize!r}")
        if ranges is not None and not isinstance(ranges, ScenarioRanges):
            raise ValueError(f"ranges must be a ScenarioRanges, got {ranges!r}")
        check_range("design_point_fraction", design_point_fraction, 0.0, 1.0)
        check_range("control_interval_s", control_interval_s, 0.0, 5.0, low_open=True)
        if isinstance(n_beads, bool) or not isinstance(n_beads, int) or not 2 <= n_beads <= 2000:
            raise ValueError(f"n_beads must be an integer in [2, 2000], got {n_beads!r}")
        if observation not in ("sensor", "privileged"):
            raise ValueError(f"observation must be 'sensor' or 'privileged', got {observation!r}")
        if objective is not None and not isinstance(objective, ObjectiveParams):
            raise ValueError(f"objective must be an ObjectiveParams, got {objective!r}")
        check_range("max_flight_time_s", max_flight_time_s, 0.0, 1e4, low_open=True)
        self.tail_beads = check_tail_beads(tail_beads)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        try:
            self.passive_schedule = passive_law_from_spec(passive_law)
        except ValueError as err:
            raise ValueError(f"passive_law: {err}") from None
        self.base_scenario = (scenario if scenario is not None else Scenario()).replace(n_beads=n_beads)
        self.passive_law = law_for(self.passive_schedule, self.base_scenario)
        """The passive law of the current episode (``passive_schedule``'s law for its scenario)."""
        self.interface = interface_from_spec(interface if interface is not None else BrakeForce())
        self.interface.check(self.passive_law)

        self.randomize = randomize
        self.ranges = ranges if ranges is not None else ScenarioRanges()
        self.design_point_fraction = float(design_point_fraction)
        self.control_interval_s = float(control_interval_s)
        self.n_beads = n_beads
        self.observation_mode = observation
        self.objective = objective if objective is not None else ObjectiveParams()
        self.max_flight_time_s = float(max_flight_time_s)
        self.render_mode = render_mode

        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.interface.size,), dtype=np.float32)
        high = SENSOR_HIGH if observation == "sensor" else np.concatenate([SENSOR_HIGH, PRIVILEGED_HIGH])
        self._obs_low = np.zeros_like(high)
        self._obs_high = high
        self.observation_space = spaces.Box(self._obs_low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        self.scenario = self.base_scenario
        self.sim: Deployment | None = None
        self._rest: TailFlight | None = None
        self._terms = dict.fromkeys(TERMS, 0.0)
        self._done = False
        self._renderer: Any = None
        self._history: list[tuple[float, float, float]] = []

    # -- the objective ---------------------------------------------------------------------
    @property
    def initial_objective(self) -> float:
        """``J_0``, the running objective at release: the return of an episode is ``-J + J_0``."""
        return sum(self._running_terms(0.0, 0.0, 0.0, 0.0, self.scenario.tether.length_ft, 0.0).values())

    def _running_terms(
        self, accel_g: float, time_s: float, payout_ft: float, load_lbf: float, length_ft: float, miss_ft: float
    ) -> dict[str, float]:
        q = self.objective
        t_ss = time_s + max(length_ft - payout_ft, 0.0) / q.undeployed_rate_fps
        values = (accel_g, t_ss, load_lbf, miss_ft)
        limits = (q.accel_limit_g, q.steady_time_limit_s, q.load_limit_lbf, q.miss_limit_ft)
        return {
            name: objective_term(x, lim, q.sharpness, w)
            for name, x, lim, w in zip(TERMS, values, limits, q.weights, strict=True)
        }

    # -- Gymnasium API ---------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start an episode at release (see the module docstring's Starting State)."""
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"scenario"}
        if unknown:
            raise ValueError(f"reset options must be among ['scenario'], got {sorted(unknown)}")
        if options.get("scenario") is not None:
            pinned = options["scenario"]
            if not isinstance(pinned, Scenario):
                raise ValueError(f"options['scenario'] must be a Scenario, got {pinned!r}")
            self.scenario = pinned.replace(n_beads=self.n_beads)
        elif self.randomize and not (
            self.design_point_fraction > 0.0 and self.np_random.random() < self.design_point_fraction
        ):
            self.scenario = self.ranges.sample(self.np_random, self.base_scenario)
        else:
            self.scenario = self.base_scenario
        self.passive_law = law_for(self.passive_schedule, self.scenario)
        self.sim = Deployment(self.scenario, self.passive_law)
        self._rest = None
        if self.control_interval_s < self.sim.dt * (1 - 1e-9):
            raise ValueError(
                f"control_interval_s must be at least the physics step {self.sim.dt:.3g} s, "
                f"got {self.control_interval_s}"
            )
        self._steps_per_control = max(1, round(self.control_interval_s / self.sim.dt))
        self._terms = self._running_terms(0.0, 0.0, 0.0, 0.0, self.scenario.tether.length_ft, 0.0)
        self._done = False
        self._history = [(0.0, 0.0, 0.0)]
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info({})

    def brake_coefficients(self, action: np.ndarray) -> np.ndarray:
        """The kernel's brake coefficients (SI) of an action: the one place actions are scaled.

        Clips to [-1, 1] and hands the action to the interface; raises ``ValueError`` on a
        NaN or infinite action or one of the wrong size.
        """
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.size != self.interface.size:
            raise ValueError(f"action must hold {self.interface.size} number(s), got shape {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a.tolist()!r}")
        return self.interface.coefficients(np.clip(a, -1.0, 1.0), self.passive_law, self.scenario.tether.length_ft)

    @property
    def neutral_action(self) -> np.ndarray:
        """The action that commands nothing beyond the passive law (the interface's)."""
        return self.interface.neutral

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Hold the command over one control interval (or to impact once the line is out)."""
        sim = self.sim
        duration_s = self.begin_step(action)
        assert sim is not None
        diverged = False
        try:
            status = sim.advance(duration_s, stop_at_lock=True)
            if status == dyn.STATUS_LOCKED:  # no authority left: fly to impact (or the time limit)
                self.fly_rest()
        except SimulationDivergedError:
            diverged = True
        return self.end_step(diverged)

    # -- a step in three parts, so that a batch can run the physics of many envs at once -----
    def begin_step(self, action: np.ndarray) -> float:
        """Set the brake from ``action``; the flight time the step asks the physics for [s]."""
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        if self._done:
            raise RuntimeError("the episode has ended: call reset()")
        self.sim.set_brake(self.brake_coefficients(action))
        return min(self._steps_per_control * self.sim.dt, self.flight_time_left_s)

    @property
    def deployment(self) -> Deployment:
        """The deployment in flight (after :meth:`reset`)."""
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        return self.sim

    def fly_rest(self) -> None:
        """Once the reel has locked: the rest of the flight, to impact or the time limit.

        At the env's own count, or with ``tail_beads`` its settled end on a coarse line
        (:meth:`rest_with_tail`).
        """
        sim = self.deployment
        if self.tail_beads is None:
            sim.advance(self.flight_time_left_s)
        else:
            self.rest_with_tail().fly()

    def rest_with_tail(self) -> TailFlight:
        """With ``tail_beads``, once the reel has locked: the rest of the flight, for the caller to fly.

        :meth:`fly_rest` flies it here; a batch flies many together (:func:`tether_env.tail.fly_many`).
        """
        if self.tail_beads is None or not self.deployment.locked:
            raise RuntimeError("rest_with_tail needs tail_beads and a locked reel")
        self._rest = TailFlight(self.deployment, self.tail_beads, self.max_flight_time_s, self.objective)
        return self._rest

    @property
    def landed(self) -> bool:
        """Whether the flight (its coarse tail, if it took one) has reached the ground."""
        tail = self._rest.tail if self._rest is not None else None
        return (tail if tail is not None else self.deployment).impacted

    @property
    def flight_time_left_s(self) -> float:
        """Flight time left before the episode is truncated [s]."""
        assert self.sim is not None
        return max(self.max_flight_time_s - self.sim.time_s, 0.0)

    def end_step(self, diverged: bool) -> tuple[np.ndarray, float, bool, bool, dict]:
        """The step's observation, reward, flags and info, once the physics has run.

        ``diverged``: whether the physics raised :class:`SimulationDivergedError`.
        """
        sim = self.sim
        assert sim is not None
        final: dict[str, float] | None = None
        tail = self._rest.tail if self._rest is not None else None
        if not diverged and self.landed:
            try:
                if self.tail_beads is None:
                    nominal = nominal_impact_ft(self.scenario)
                else:
                    nominal = nominal_impact_with_tail_ft(self.scenario, self.tail_beads)
                final = compute_metrics(tail_result(sim, tail), nominal, self.objective)
            except SimulationDivergedError:
                diverged = True
        if final is not None:
            new = {name: final[f"J_{name}"] for name in TERMS}
        else:
            sc = sim.sc
            new = self._running_terms(
                float(sc[dyn.S_MAX_ACCEL]) / STANDARD_GRAVITY_M_S2,
                sim.time_s,
                float(sc[dyn.S_PAYOUT]) / FOOT_M,
                float(sc[dyn.S_MAX_TENSION]) / POUND_FORCE_N,
                self.scenario.tether.length_ft,
                0.0,
            )
            if diverged or not all(math.isfinite(v) for v in new.values()):
                diverged = True
                new = dict(self._terms)
        reward_terms = {f"reward_{name}": -(new[name] - self._terms[name]) for name in TERMS}
        reward_terms["reward_diverged"] = -DIVERGED_J if diverged else 0.0
        reward = float(sum(reward_terms.values()))
        self._terms = new
        terminated = diverged or final is not None
        end = tail if tail is not None else sim
        truncated = not terminated and end.time_s >= self.max_flight_time_s - 0.5 * end.dt
        self._done = terminated or truncated
        info = self._info(reward_terms)
        info["diverged"] = diverged
        if self._done:
            info["metrics"] = final  # None for a diverged or truncated episode, never absent
        self._history.append((sim.time_s, info["payout_ft"], info["reel_tension_lbf"]))
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, truncated, info

    # -- observation and info -------------------------------------------------------------------
    def _observation(self) -> np.ndarray:
        assert self.sim is not None
        sim, sc = self.sim, self.sim.sc
        altitude_ft = -sim.pos[0, 2] / FOOT_M - self.scenario.environment.ground_altitude_ft
        speed_fps = float(np.linalg.norm(sim.vel[0])) / FOOT_M
        obs = [
            sc[dyn.S_PAYOUT] / FOOT_M / SENSOR_SCALES["payout"],
            sc[dyn.S_RATE] / FOOT_M / SENSOR_SCALES["payout_rate"],
            sc[dyn.S_REEL_TENSION] / POUND_FORCE_N / SENSOR_SCALES["reel_tension"],
            speed_fps / SENSOR_SCALES["lead_speed"],
            altitude_ft / SENSOR_SCALES["altitude"],
            sim.time_s / SENSOR_SCALES["time"],
        ]
        if self.observation_mode == "privileged":
            s = self.scenario
            obs += [
                s.drop_speed_fps / PRIVILEGED_SCALES["drop_speed"],
                s.mass_ratio / PRIVILEGED_SCALES["mass_ratio"],
                s.drag_ratio / PRIVILEGED_SCALES["drag_ratio"],
                s.tether_stiffness_lbf / PRIVILEGED_SCALES["tether_stiffness"],
            ]
        out = np.nan_to_num(np.asarray(obs, dtype=np.float64), nan=0.0)
        return np.clip(out, self._obs_low, self._obs_high).astype(np.float32)

    def _info(self, reward_terms: dict[str, float]) -> dict[str, Any]:
        assert self.sim is not None
        sc = self.sim.sc
        lbf = 1.0 / POUND_FORCE_N
        ftlbf = lbf / FOOT_M
        info: dict[str, Any] = dict(reward_terms)
        info.update({f"J_{name}": value for name, value in self._terms.items()})
        info.update(
            {
                "time_s": self.sim.time_s,
                "reel_tension_lbf": float(sc[dyn.S_REEL_TENSION]) * lbf,
                "max_tension_lbf": float(sc[dyn.S_MAX_TENSION]) * lbf,
                "follower_accel_g": float(sc[dyn.S_ACCEL]) / STANDARD_GRAVITY_M_S2,
                "payout_ft": float(sc[dyn.S_PAYOUT]) / FOOT_M,
                "payout_rate_fps": float(sc[dyn.S_RATE]) / FOOT_M,
                "brake_force_lbf": float(sc[dyn.S_BRAKE_FORCE]) * lbf,
                "work_brake_ft_lbf": float(sc[dyn.S_W_BRAKE]) * ftlbf,
                "work_drag_ft_lbf": float(sc[dyn.S_W_DRAG]) * ftlbf,
                "work_damping_ft_lbf": float(sc[dyn.S_W_DAMP]) * ftlbf,
                "locked": self.sim.locked,
            }
        )
        return info

    # -- rendering ---------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """Draw the tether, both projectiles and a strip of pay-out and tension (``render_mode``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self.sim is None:
            raise RuntimeError("call reset() before render()")
        from .render import EnvRenderer

        if self._renderer is None:
            self._renderer = EnvRenderer(human=self.render_mode == "human", fps=self.metadata["render_fps"])
        history = np.asarray(self._history, dtype=float)
        frame = self._renderer.draw(
            node_positions_ft=self.sim.node_positions_m() / FOOT_M,
            time_s=history[:, 0],
            payout_ft=history[:, 1],
            tension_lbf=history[:, 2],
            tether_length_ft=self.scenario.tether.length_ft,
        )
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        """Release the renderer's window or figure."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # figures do not pickle; a new one is made on demand
        return state
