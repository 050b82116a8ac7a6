"""Design of a reel law's (R1, R2) by Nelder-Mead on the objective J, as the paper did.

``python -m tether_env.design --law llm|lrm|taper [--at NAME] [--json PATH]`` starts from
the law's default values (the paper's for LLM and LRM), designs for the scenarios named
by ``--at`` and saves the design as JSON. The names (:data:`DESIGN_POINTS`):

- ``design_point``: the paper's scenario;
- ``drop_speed_400``, ``drop_speed_650``, ``drop_speed_900``, ``drag_ratio_1.25``,
  ``drag_ratio_5``, ``mass_ratio_0.005``, ``mass_ratio_0.03``: the points of the paper's
  Figs. 11-18, one condition changed from the design point;
- ``distribution``: the mean J over :data:`DISTRIBUTION_SIZE` scenarios drawn from the
  randomised env's ranges (:class:`~tether_env.params.ScenarioRanges`) with seed
  :data:`DISTRIBUTION_SEED`: the strongest fixed law over the whole distribution.

The package's designs live in ``tether_env/data/designs/<law>_<name>.json`` and load
with :func:`load_design`.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize

from ..laws import LAWS, ReelLaw, make_law
from ..metrics import DIVERGED_J
from ..params import ObjectiveParams, Scenario, ScenarioRanges
from ..provenance import command_line
from ..schedule import PassiveLaw, ScheduledLaw
from ..simulate import SimulationDivergedError, simulate

DESIGN_POINTS: dict[str, dict[str, float]] = {
    "design_point": {},
    "drop_speed_400": {"drop_speed_fps": 400.0},
    "drop_speed_650": {"drop_speed_fps": 650.0},
    "drop_speed_900": {"drop_speed_fps": 900.0},
    "drag_ratio_1.25": {"drag_ratio": 1.25},
    "drag_ratio_5": {"drag_ratio": 5.0},
    "mass_ratio_0.005": {"mass_ratio": 0.005},
    "mass_ratio_0.03": {"mass_ratio": 0.03},
}
"""Single design scenarios by name: changes from the paper's scenario (Figs. 11-18)."""

DISTRIBUTION_SIZE = 24
"""Scenarios in the ``distribution`` design set."""
DISTRIBUTION_SEED = 20_261_212
"""Seed of the ``distribution`` design set (not the seed of any evaluation set)."""
DESIGN_NAMES = (*DESIGN_POINTS, "distribution")
DESIGNABLE_LAWS = ("llm", "lrm", "taper")


def design_scenarios(name: str, base: Scenario | None = None) -> list[Scenario]:
    """The scenarios a named design is made for (see the module docstring)."""
    base = base if base is not None else Scenario()
    if name == "distribution":
        return ScenarioRanges().draw(DISTRIBUTION_SIZE, DISTRIBUTION_SEED, base)
    if name not in DESIGN_POINTS:
        raise ValueError(f"design name must be one of {list(DESIGN_NAMES)}, got {name!r}")
    return [base.replace(**DESIGN_POINTS[name])]


def load_design(law: str, name: str) -> ReelLaw:
    """A saved design of the package: ``load_design("llm", "distribution")``.

    Reads ``tether_env/data/designs/<law>_<name>.json`` (made by the command stored in it).
    """
    if law not in DESIGNABLE_LAWS:
        raise ValueError(f"law must be one of {list(DESIGNABLE_LAWS)}, got {law!r}")
    if name not in DESIGN_NAMES:
        raise ValueError(f"design name must be one of {list(DESIGN_NAMES)}, got {name!r}")
    path = resources.files("tether_env").joinpath(f"data/designs/{law}_{name}.json")
    if not path.is_file():
        raise ValueError(f"no saved design {law}_{name}; make it with: python -m tether_env.design "
                         f"--law {law} --at {name} --json tether_env/data/designs/{law}_{name}.json")
    data = json.loads(path.read_text())
    return LAWS[law]().with_design_parameters(float(data["r1"]), float(data["r2"]))


@dataclass
class DesignResult:
    """The outcome of :func:`design`."""

    law: ReelLaw
    """The designed law."""
    objective_J: float
    """Mean J over the design scenarios at the designed parameters."""
    initial_J: float
    """Mean J at the starting parameters."""
    n_evaluations: int
    converged: bool
    message: str
    history: list[tuple[tuple[float, ...], float]] = field(default_factory=list)
    """Every evaluated (parameters, J) in order."""

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready summary."""
        return {
            "law": self.law.name,
            "r1": self.law.design_parameters[0],
            "r2": self.law.design_parameters[1],
            "objective_J": self.objective_J,
            "initial_J": self.initial_J,
            "n_evaluations": self.n_evaluations,
            "converged": self.converged,
            "message": self.message,
        }


def mean_objective(
    law: ReelLaw, scenarios: Sequence[Scenario], objective: ObjectiveParams | None = None, step_scale: float = 1.0
) -> float:
    """Mean J of a law over scenarios; :data:`DIVERGED_J` for a diverging run."""
    total = 0.0
    for scenario in scenarios:
        try:
            total += simulate(law, scenario, objective=objective, step_scale=step_scale).metrics["objective_J"]
        except SimulationDivergedError:
            total += DIVERGED_J
    return total / len(scenarios)


def design(
    law: str | ReelLaw,
    scenario: Scenario | None = None,
    *,
    scenarios: Sequence[Scenario] | None = None,
    objective: ObjectiveParams | None = None,
    x0: Sequence[float] | None = None,
    max_evaluations: int = 200,
    xatol: float = 1e-3,
    fatol: float = 1e-4,
    step_scale: float = 1.0,
    verbose: bool = False,
) -> DesignResult:
    """Find a law's (R1, R2) minimising J with scipy's Nelder-Mead simplex.

    Parameters
    ----------
    law : str or ReelLaw
        ``"lrm"``, ``"llm"`` or a law with design parameters; its parameters are the start.
    scenario : Scenario, optional
        The design point (the paper's by default).
    scenarios : sequence of Scenario, optional
        Design for the mean J over these instead of one scenario.
    objective : ObjectiveParams, optional
        The objective's thresholds and definitions.
    x0 : (R1, R2), optional
        Start instead of the law's parameters (the paper's values for "lrm", "llm").
    max_evaluations : int
        Budget of simulations per design scenario.
    xatol, fatol : float
        Nelder-Mead tolerances, in the scaled parameters (relative to the start) and in J.
    """
    base = make_law(law)
    if len(base.design_parameters) != 2:
        raise ValueError(f"law must have design parameters (R1, R2), like 'lrm' or 'llm'; got {base!r}")
    start = np.asarray(x0 if x0 is not None else base.design_parameters, dtype=float)
    if start.size != 2 or not np.all(np.isfinite(start)) or np.any(start == 0.0):
        raise ValueError(f"x0 must be two finite non-zero numbers (R1, R2), got {start!r}")
    cases = list(scenarios) if scenarios is not None else [scenario if scenario is not None else Scenario()]
    history: list[tuple[tuple[float, ...], float]] = []

    def evaluate(scaled: np.ndarray) -> float:
        params = tuple(float(v) for v in scaled * start)
        if params[0] < 0.0:
            j = DIVERGED_J  # a negative gain is not a brake
        else:
            j = mean_objective(base.with_design_parameters(*params), cases, objective, step_scale)
        history.append((params, j))
        if verbose:
            print(f"  eval {len(history):4d}: R1 = {params[0]:.6g}, R2 = {params[1]:.6g}, J = {j:.6g}", flush=True)
        return j

    initial = evaluate(np.ones(2))
    res = minimize(
        evaluate,
        np.ones(2),
        method="Nelder-Mead",
        options={"maxfev": max_evaluations, "xatol": xatol, "fatol": fatol, "initial_simplex": None},
    )
    best = min(history, key=lambda h: h[1])
    return DesignResult(
        law=base.with_design_parameters(*best[0]),
        objective_J=best[1],
        initial_J=initial,
        n_evaluations=len(history),
        converged=bool(res.success),
        message=str(res.message),
        history=history,
    )


def law_from_spec(spec: str | ReelLaw) -> ReelLaw:
    """A law from a specification.

    A law object, ``"none"``, ``"llm"``, ``"lrm"``, ``"taper"`` (default parameters, the
    paper's for LLM and LRM), or ``"LAW:NAME"`` for a saved design (``"llm:distribution"``,
    see :func:`load_design`).
    """
    if isinstance(spec, ReelLaw):
        return spec
    if isinstance(spec, str) and ":" in spec:
        law, name = spec.split(":", 1)
        return load_design(law, name)
    if isinstance(spec, str) and spec in LAWS and spec != "constant":
        return make_law(spec)
    raise ValueError(
        f"law must be a ReelLaw, one of ['none', 'llm', 'lrm', 'taper'] or 'LAW:NAME' with LAW in "
        f"{list(DESIGNABLE_LAWS)} and NAME in {list(DESIGN_NAMES)}, got {spec!r}"
    )


def load_schedule(law: str = "taper", name: str = "scheduled") -> ScheduledLaw:
    """A saved schedule of the package: ``tether_env/data/designs/<law>_<name>.json``.

    The file names its base design (``"taper:distribution"``) and the weights of each
    scheduled parameter (:class:`~tether_env.schedule.ScheduledLaw`), and stores the command
    that made it.
    """
    path = resources.files("tether_env").joinpath(f"data/designs/{law}_{name}.json")
    if not path.is_file():
        raise ValueError(f"no saved schedule {law}_{name}; make it with: python scripts/scheduled_taper.py "
                         f"--design-json tether_env/data/designs/{law}_{name}.json")
    data = json.loads(path.read_text())
    base_law, base_name = data["base_design"].split(":", 1)
    weights = {p: tuple(float(x) for x in w) for p, w in data["weights"].items()}
    return ScheduledLaw(load_design(base_law, base_name), weights, name=f"{law}:{name}")


SCHEDULES = ("taper:scheduled",)
"""The package's saved schedules, as passive-law specifications."""


def passive_law_from_spec(spec: str | PassiveLaw) -> PassiveLaw:
    """A passive law: any of :func:`law_from_spec`'s, a schedule of :data:`SCHEDULES` or a ScheduledLaw.

    ``"taper:scheduled"`` loads with :func:`load_schedule`; a
    :class:`~tether_env.schedule.ScheduledLaw` is taken as it is.
    """
    if isinstance(spec, ScheduledLaw):
        return spec
    if isinstance(spec, str) and spec in SCHEDULES:
        return load_schedule(*spec.split(":", 1))
    return law_from_spec(spec)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: design a law for named scenarios and save it as JSON."""
    parser = argparse.ArgumentParser(
        prog="python -m tether_env.design", description="Nelder-Mead design of a reel law's (R1, R2) on J."
    )
    parser.add_argument("--law", choices=DESIGNABLE_LAWS, required=True,
                        help="law to design, from its default R1, R2 (the paper's for llm and lrm)")
    parser.add_argument("--at", choices=DESIGN_NAMES, default="design_point",
                        help="scenarios to design for (see the module docstring)")
    parser.add_argument("--json", type=Path, default=None, help="where to save the design (default: design_<law>.json)")
    parser.add_argument("--max-evaluations", type=int, default=200, help="simulation budget of the simplex")
    parser.add_argument("--n-beads", type=int, default=None,
                        help="beads of the tether in every design scenario (default: the scenario's, 100)")
    parser.add_argument("--verbose", action="store_true", help="print every evaluation")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    base = Scenario() if args.n_beads is None else Scenario().replace(n_beads=args.n_beads)
    cases = design_scenarios(args.at, base)
    result = design(args.law, scenarios=cases, max_evaluations=args.max_evaluations, verbose=args.verbose)
    out = result.to_json()
    out["design"] = args.at
    out["n_scenarios"] = len(cases)
    out["n_beads"] = cases[0].n_beads
    out["wall_time_s"] = round(time.perf_counter() - t0, 1)
    out["command"] = command_line("tether_env.design", argv)
    print(f"{args.law.upper()} designed: R1 = {out['r1']:.6g}, R2 = {out['r2']:.6g}, "
          f"J = {out['objective_J']:.6g} (from {out['initial_J']:.6g}, {out['n_evaluations']} simulations)")
    path = args.json or Path(f"design_{args.law}_{args.at}.json")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"saved {path}")
    return 0 if math.isfinite(out["objective_J"]) else 1


