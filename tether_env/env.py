"""TetherReel-v0: the reel brake of a tether deployment as a Gymnasium environment.

## Description
A lead projectile and a follower fall from 25,000 ft, joined by a 1000 ft tether that
unreels from a braked reel on the lead (the paper's bead-chain model,
:mod:`tether_env.physics`). At full length the line snatches. The agent is the reel
brake: every control interval (0.1 s by default) it sets a brake force, or in the
``"rate"`` mode the pay-out rate limit of a stiff clutch, or in the ``"taper"`` mode the
deceleration of a tapered rate limit, and the physics runs at its own step inside one
compiled call with the command held.

``TetherReel-v0`` flies the paper's scenario (the design point); ``TetherReelRandom-v0``
draws drop speed, mass ratio, drag ratio and tether stiffness at every reset from
``ranges`` (:class:`~tether_env.params.ScenarioRanges`).

## Action Space
``Box(-1, 1, (1,), float32)`` (``(2,)`` in the ``"taper_spring"`` mode, ``(3,)`` in the
``"taper_spring_select"`` mode). An action ``a`` is
clipped to [-1, 1], then mapped in one place (:meth:`TetherReelEnv.command_from_action`) to a
command, with ``u = (a + 1) / 2``:

| mode      | command                                   | range                          |
|-----------|-------------------------------------------|--------------------------------|
| `"brake"` | brake force ``u * force_max_lbf`` [lbf]   | 0 to 1000 lbf by default       |
| `"rate"`  | pay-out rate limit ``u * rate_max_fps``   | 0 to 500 ft/s by default       |
| `"taper"` | taper deceleration ``R1 * taper_range**a`` | R1 / 4 to 4 R1 by default [ft/s^2] |
| `"taper_spring"` | ``a[0]`` as in `"taper"`; spring engaged iff ``a[1] > 0`` | its gain, or 0 [lbf/ft] |
| `"taper_spring_select"` | first action: (1, 1) held iff ``a[2] > 0``; else as `"taper_spring"` | for the episode |

``force_max_lbf`` (1000 lbf) exceeds the largest force the paper's laws apply at the
design point (LRM 421 lbf, LLM 173 lbf). In the ``"rate"`` mode a clutch with the LRM's
gain (1697.26 lbf/(ft/s)^2, or the passive law's own) resists any rate above the limit
at every physics step. A NaN or infinite action raises ``ValueError``.

A ``passive_law`` ("none", "llm", "lrm", "taper", "llm:NAME" for a saved design, or a
:class:`~tether_env.laws.ReelLaw`) acts at every physics step beside the command; with
``a = -1`` (no command) the env flies that law exactly as :func:`tether_env.simulate` does.
In the ``"rate"`` mode the command replaces the passive law's rate cap. The ``"taper"``
mode needs a tapered rate limit as the passive law (``"taper"`` or ``"taper:NAME"``): the
action scales its deceleration R1 by ``taper_range**a`` (4 by default), so ``a = 0``
flies the passive law exactly and a policy learns only how to adapt its braking
strength; its cap R2 and final rate stay. The ``"taper_spring"`` mode needs a taper with an
LLM spring beside its clutch (``"taper:distribution+llm:design_point"``): ``a[0]`` scales
the deceleration and ``a[1]`` engages (``> 0``) or releases the spring, whose gain and start
stay as designed (:meth:`TetherReelEnv.spring_gain_from_action`): a policy can fly the
taper alone, the spring alone (taper loosened) or both. The action that leaves the
passive law as it is, :attr:`TetherReelEnv.neutral_action`, is -1 in the ``"brake"`` mode,
0 in the ``"taper"`` mode and (0, 1) in the ``"taper_spring"`` mode (in the ``"rate"``
mode, +1 gives the highest limit).

The ``"taper_spring_select"`` mode adds a choice made once, at release: if the first
action's ``a[2] > 0`` the spring is engaged and the taper set to its loosest
(``a = (1, 1)`` of the ``"taper_spring"`` mode) for the whole episode, every later action
ignored; otherwise the episode flies as in the ``"taper_spring"`` mode (every later
``a[2]`` ignored). With ``"taper:distribution+llm:design_point"`` and ``taper_range=8``
the first is, at the design point and 100 beads, the LLM designed there exactly (the
loosened taper never binds), and elsewhere the LLM's spring with the taper as a safety
net. The choice is one action, made at release from what the policy observes then; the
same choice made step by step takes a run of consistent actions to show its worth. The neutral action is
(0, 1, -1), the passive law; :attr:`TetherReelEnv.held` holds the choice.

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
bounds [0, 100]. In the ``"taper_spring_select"`` mode a last entry is 1 once the spring
with the loosest taper was selected, else 0, bounds [0, 1].

## Rewards
The objective J of Eqs. 15-16 (:func:`tether_env.metrics.objective`) is the sum of four
terms ``C_k exp(k (x_k / x_lim,k - 1))`` of peak follower acceleration, time to steady
state, peak tether load and miss distance. Each step pays minus the change of each
term's running value, the value the term would have if the episode's record ended now:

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
Terminated at the lead's ground impact. Once the line is fully out the brake has no more
authority, so the step in which the reel locks integrates the rest of the flight with the
full model, and the episode ends there; nothing is approximated. A line that never comes
fully out flies at the control interval until impact. Truncation only through
``max_episode_steps`` at registration (2000 steps, 200 s of flight at 0.1 s). A
diverging simulation terminates with ``info["diverged"] = True`` and a reward term
``reward_diverged = -DIVERGED_J`` (1e6). The final step's ``info["metrics"]`` holds the
episode's metrics with the keys of :func:`tether_env.simulate`.

## Arguments
| argument             | default      | meaning                                                            |
|----------------------|--------------|--------------------------------------------------------------------|
| `scenario`           | paper's      | base :class:`~tether_env.params.Scenario`                           |
| `randomize`          | False        | draw the four conditions from `ranges` at each reset                |
| `ranges`             | see right    | :class:`~tether_env.params.ScenarioRanges`: drop speed 400-900 ft/s, |
|                      |              | mass ratio 0.5-5 %, drag ratio 1.25-5, stiffness 0.5-2x the paper's  |
| `design_point_fraction` | 0      | with `randomize`, chance in [0, 1] that a reset flies `scenario`   |
| `control_interval_s` | 0.1          | time a command is held [s], in (0, 5], a whole number of physics steps |
| `n_beads`            | 100          | tether beads, integer in [2, 2000] (replaces the scenario's)        |
| `force_max_lbf`      | 1000         | brake force of `a = 1` [lbf], in (0, 1e5]                           |
| `rate_max_fps`       | 500          | rate limit of `a = 1` in the `"rate"` mode [ft/s], in (0, 5000]     |
| `taper_range`        | 4            | taper deceleration factor of `a = 1` (`"taper"` modes), in (1, 100] |
| `action`             | `"brake"`    | `"brake"`, `"rate"`, `"taper"`, `"taper_spring"` or `"taper_spring_select"` |
| `passive_law`        | `"none"`     | law acting at every physics step (see Action Space)                |
| `observation`        | `"sensor"`   | `"sensor"` or `"privileged"`                                        |
| `objective`          | paper's      | :class:`~tether_env.params.ObjectiveParams`: J's constants          |
| `render_mode`        | None         | None, `"rgb_array"` or `"human"`                                    |

An unknown argument raises ``ValueError`` too. ``reset(options={"scenario": s})`` flies
scenario ``s`` (its bead count replaced by ``n_beads``) for that episode, for evaluation
on a fixed set.

## Version History
- v0: initial version.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import physics as dyn
from .design import law_from_spec
from .laws import CommandedBrake, ReelLaw, TaperedRateLimit
from .metrics import compute_metrics, objective_term
from .params import ObjectiveParams, Scenario, ScenarioRanges, check_range
from .simulate import Deployment, SimulationDivergedError, nominal_impact_ft
from .units import FOOT_M, POUND_FORCE_N, STANDARD_GRAVITY_M_S2

DIVERGED_J = 1e6
"""Objective charged to a diverged episode (through ``reward_diverged``)."""

ACTION_MODES = ("brake", "rate", "taper", "taper_spring", "taper_spring_select")
"""The env's action modes (see the module docstring)."""
TAPER_MODES = ("taper", "taper_spring", "taper_spring_select")
"""Action modes on a tapered rate limit."""
SPRING_MODES = ("taper_spring", "taper_spring_select")
"""Action modes that engage a taper's LLM spring."""
HELD_ACTION = np.array([1.0, 1.0, 0.0])
"""The action the ``"taper_spring_select"`` mode holds once chosen: the spring engaged, the taper at its loosest."""
TAPER_ACTION_RANGE = 4.0
"""Default ``taper_range``: in the ``"taper"`` mode action +-1 multiplies or divides the passive taper's
deceleration by it [-]."""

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
    "scenario", "randomize", "ranges", "design_point_fraction", "control_interval_s", "n_beads", "force_max_lbf",
    "rate_max_fps", "taper_range", "action", "passive_law", "observation", "objective", "render_mode",
)
"""The constructor's arguments (see the module docstring's Arguments table)."""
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
        force_max_lbf: float = 1000.0,
        rate_max_fps: float = 500.0,
        taper_range: float = TAPER_ACTION_RANGE,
        action: str = "brake",
        passive_law: str | ReelLaw = "none",
        observation: str = "sensor",
        objective: ObjectiveParams | None = None,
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
        check_range("force_max_lbf", force_max_lbf, 0.0, 1e5, low_open=True)
        check_range("rate_max_fps", rate_max_fps, 0.0, 5000.0, low_open=True)
        check_range("taper_range", taper_range, 1.0, 100.0, low_open=True)
        if action not in ACTION_MODES:
            raise ValueError(f"action must be one of {list(ACTION_MODES)}, got {action!r}")
        if observation not in ("sensor", "privileged"):
            raise ValueError(f"observation must be 'sensor' or 'privileged', got {observation!r}")
        if objective is not None and not isinstance(objective, ObjectiveParams):
            raise ValueError(f"objective must be an ObjectiveParams, got {objective!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        try:
            self.passive_law = law_from_spec(passive_law)
        except ValueError as err:
            raise ValueError(f"passive_law: {err}") from None
        if isinstance(self.passive_law, CommandedBrake):
            raise ValueError("passive_law must be a passive law, not a CommandedBrake")
        if action in TAPER_MODES and not isinstance(self.passive_law, TaperedRateLimit):
            raise ValueError(f"action={action!r} needs a tapered rate limit as passive_law ('taper' or 'taper:NAME'), "
                             f"got {passive_law!r}")
        if action in SPRING_MODES and not getattr(self.passive_law, "spring_gain_lbf_ft", 0.0) > 0.0:
            raise ValueError(f"action={action!r} needs a taper with an LLM spring as passive_law "
                             f"(e.g. 'taper:distribution+llm:design_point'), got {passive_law!r}")

        self.base_scenario = (scenario if scenario is not None else Scenario()).replace(n_beads=n_beads)
        self.randomize = randomize
        self.ranges = ranges if ranges is not None else ScenarioRanges()
        self.design_point_fraction = float(design_point_fraction)
        self.control_interval_s = float(control_interval_s)
        self.n_beads = n_beads
        self.force_max_lbf = float(force_max_lbf)
        self.rate_max_fps = float(rate_max_fps)
        self.taper_range = float(taper_range)
        self.action_mode = action
        self.observation_mode = observation
        self.objective = objective if objective is not None else ObjectiveParams()
        self.render_mode = render_mode
        self.law = CommandedBrake(passive=self.passive_law, commanded_rate_limit=action == "rate")

        self._n_actions = {"taper_spring": 2, "taper_spring_select": 3}.get(action, 1)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self._n_actions,), dtype=np.float32)
        high = SENSOR_HIGH if observation == "sensor" else np.concatenate([SENSOR_HIGH, PRIVILEGED_HIGH])
        if action == "taper_spring_select":
            high = np.concatenate([high, [1.0]])  # the device selected at release
        self._obs_low = np.zeros_like(high)
        self._obs_high = high
        self.observation_space = spaces.Box(self._obs_low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        self.scenario = self.base_scenario
        self.sim: Deployment | None = None
        self._terms = dict.fromkeys(TERMS, 0.0)
        self._done = False
        self._renderer: Any = None
        self._history: list[tuple[float, float, float]] = []
        self.held: bool | None = None
        """``"taper_spring_select"`` mode: whether the first action chose :data:`HELD_ACTION` (None before it)."""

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
        self.sim = Deployment(self.scenario, self.law)
        if self.control_interval_s < self.sim.dt * (1 - 1e-9):
            raise ValueError(
                f"control_interval_s must be at least the physics step {self.sim.dt:.3g} s, "
                f"got {self.control_interval_s}"
            )
        self._steps_per_control = max(1, round(self.control_interval_s / self.sim.dt))
        self._terms = self._running_terms(0.0, 0.0, 0.0, 0.0, self.scenario.tether.length_ft, 0.0)
        self._done = False
        self._history = [(0.0, 0.0, 0.0)]
        self.held = None
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info({}, final=None)

    def command_from_action(self, action: np.ndarray) -> float:
        """The command of an action (the one place actions are scaled): force [lbf] or rate limit [ft/s].

        Clips to [-1, 1]; raises ``ValueError`` on NaN or infinite actions.
        """
        a0 = float(np.clip(self._checked_action(action)[0], -1.0, 1.0))
        if self.action_mode in TAPER_MODES:
            assert isinstance(self.passive_law, TaperedRateLimit)
            return self.passive_law.r1 * self.taper_range**a0
        u = 0.5 * (a0 + 1.0)
        return u * (self.force_max_lbf if self.action_mode == "brake" else self.rate_max_fps)

    def spring_gain_from_action(self, action: np.ndarray) -> float:
        """The LLM spring's gain [lbf/ft] in the spring modes: the passive law's if ``a[1] > 0``, else 0."""
        if self.action_mode not in SPRING_MODES:
            raise ValueError(f"spring_gain_from_action needs action in {list(SPRING_MODES)}, not {self.action_mode!r}")
        a = self._checked_action(action)
        assert isinstance(self.passive_law, TaperedRateLimit)
        return self.passive_law.spring_gain_lbf_ft if a[1] > 0.0 else 0.0

    def _checked_action(self, action: np.ndarray) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.size != self._n_actions:
            raise ValueError(f"action must hold {self._n_actions} number(s), got shape {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a.tolist()!r}")
        return a

    @property
    def neutral_action(self) -> np.ndarray:
        """The action that leaves the passive law as it is.

        -1 (no force), +1 (the highest rate limit), 0 (the passive taper) or (0, 1) (the
        passive taper with its spring engaged; and the taper selected, (0, 1, -1)).
        """
        value = {"brake": [-1.0], "rate": [1.0], "taper": [0.0], "taper_spring": [0.0, 1.0],
                 "taper_spring_select": [0.0, 1.0, -1.0]}[self.action_mode]
        return np.array(value, dtype=np.float32)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Hold the command over one control interval (or to impact once the line is out)."""
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        if self._done:
            raise RuntimeError("the episode has ended: call reset()")
        if self.action_mode == "taper_spring_select":
            if self.held is None:  # the first action chooses for the whole episode
                self.held = bool(self._checked_action(action)[2] > 0.0)
            if self.held:
                action = HELD_ACTION
        command = self.command_from_action(action)
        sim = self.sim
        if self.action_mode == "brake":
            sim.set_command(command)
        elif self.action_mode == "rate":
            sim.set_rate_limit(command)
        else:
            sim.set_taper_deceleration(command)
            if self.action_mode in SPRING_MODES:
                sim.set_spring_gain(self.spring_gain_from_action(action))
        diverged = False
        final: dict[str, float] | None = None
        try:
            status = sim.advance(self._steps_per_control * sim.dt, stop_at_lock=True)
            if status == dyn.STATUS_LOCKED:
                sim.run_to_impact()
            if sim.impacted:
                result = sim.result()
                final = compute_metrics(result, nominal_impact_ft(self.scenario), self.objective)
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
        self._done = terminated
        info = self._info(reward_terms, final=final)
        info["diverged"] = diverged
        self._history.append((sim.time_s, info["payout_ft"], info["reel_tension_lbf"]))
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, False, info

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
        if self.action_mode == "taper_spring_select":
            obs.append(1.0 if self.held else 0.0)
        out = np.nan_to_num(np.asarray(obs, dtype=np.float64), nan=0.0)
        return np.clip(out, self._obs_low, self._obs_high).astype(np.float32)

    def _info(self, reward_terms: dict[str, float], final: dict[str, float] | None) -> dict[str, Any]:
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
        if final is not None:
            info["metrics"] = dict(final)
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
