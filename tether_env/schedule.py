"""A passive law whose parameters follow the scenario's conditions: a gain-scheduled law.

A :class:`ScheduledLaw` sets each scheduled parameter ``p`` of its base law (R1 [ft/s^2] or
R2 [ft/s] of the taper) per scenario as ``p = p0 exp(clip(w . f, -5, 5))``, where ``p0`` is the
base law's value and ``f`` (:func:`condition_features`) is 1 and the log of each condition over
the geometric centre of its training range. With every weight zero it is the base law.

It reads the scenario's mass ratio, drop speed, drag ratio and line stiffness, so it is a
*privileged* law: a yardstick for what knowing the scenario is worth to a passive law, not
a brake the lead could fly from its own sensors. The env takes it as its ``passive_law``
(``"taper:scheduled"``) and sets the law for each scenario at reset.

The package's schedule, ``tether_env/data/designs/taper_scheduled.json``
(:func:`tether_env.design.load_schedule`), is made by ``python scripts/scheduled_taper.py
--design-json PATH``: CMA-ES on the mean J over training scenarios of the distribution
design's draw (the command is stored in the file).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from .laws import ReelLaw
from .params import Scenario, ScenarioRanges

CLIP = 5.0
"""Largest ``|w . f|`` applied [-]: no schedule drives a parameter past e^5 times its base value."""
FEATURES = ("bias", "log_mass_ratio", "log_drop_speed", "log_drag_ratio", "log_stiffness")
"""The entries of :func:`condition_features`, the order of every weight vector."""


def condition_features(scenario: Scenario) -> np.ndarray:
    """``f``: 1 and the log of each condition over its training range's geometric centre [-].

    The centres are those of :class:`~tether_env.params.ScenarioRanges`' defaults; the
    stiffness's is the design point's EA times the centre of the stiffness factor's range.
    """
    ranges = ScenarioRanges()

    def centre(pair: tuple[float, float]) -> float:
        return math.sqrt(pair[0] * pair[1])

    stiffness_centre = Scenario().tether_stiffness_lbf * centre(ranges.stiffness_factor)
    return np.array([
        1.0,
        math.log(scenario.mass_ratio / centre(ranges.mass_ratio)),
        math.log(scenario.drop_speed_fps / centre(ranges.drop_speed_fps)),
        math.log(scenario.drag_ratio / centre(ranges.drag_ratio)),
        math.log(scenario.tether_stiffness_lbf / stiffness_centre),
    ])


def schedule_factor(scenario: Scenario, weights: tuple[float, ...] | np.ndarray) -> float:
    """``exp(clip(w . f, -5, 5))``: the factor a schedule with ``weights`` puts on its parameter [-].

    The dot product is added up term by term in the order of :data:`FEATURES`, neither by
    BLAS, whose kernels add in an order that depends on the CPU, nor by :func:`sum`, which
    compensates since Python 3.12: the law, and every flight of it, is then the same to the
    last bit on any machine and any Python.
    """
    exponent = 0.0
    for f, w in zip(condition_features(scenario).tolist(), np.asarray(weights, dtype=float).tolist(), strict=True):
        exponent += f * w
    return math.exp(min(max(exponent, -CLIP), CLIP))


@dataclass(frozen=True)
class ScheduledLaw:
    """A base law with some parameters scheduled on the scenario's conditions (module docstring).

    ``weights`` maps a parameter name of ``base`` (a dataclass field, e.g. ``"r1"``) to its
    five weights, in the order of :data:`FEATURES`.
    """

    base: ReelLaw
    weights: dict[str, tuple[float, ...]]
    name: str = "scheduled"

    def __post_init__(self) -> None:
        names = [f.name for f in fields(self.base)]  # type: ignore[arg-type]
        for parameter, w in self.weights.items():
            if parameter not in names:
                raise ValueError(f"weights: {parameter!r} is not a parameter of {type(self.base).__name__} "
                                 f"(one of {names})")
            if len(w) != len(FEATURES) or not all(math.isfinite(x) for x in w):
                raise ValueError(f"weights[{parameter!r}] must be {len(FEATURES)} finite numbers, got {w!r}")

    def law_for(self, scenario: Scenario) -> ReelLaw:
        """The base law with each scheduled parameter set for ``scenario``."""
        values = {p: getattr(self.base, p) * schedule_factor(scenario, w) for p, w in self.weights.items()}
        return replace(self.base, **values)  # type: ignore[type-var]


PassiveLaw = ReelLaw | ScheduledLaw
"""What the env takes as its passive law: a fixed law or one set per scenario."""


def law_for(law: PassiveLaw, scenario: Scenario) -> ReelLaw:
    """The fixed law ``law`` stands for on ``scenario``: itself, or its schedule's law there."""
    return law.law_for(scenario) if isinstance(law, ScheduledLaw) else law
