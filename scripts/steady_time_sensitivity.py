"""How far a case's metrics move under a perturbation far below any modelling error, at each bead count.

``python scripts/steady_time_sensitivity.py --case validation:2 --law none --beads 200,400,800
[--model material] [--perturbations 0,1e-12,1e-9,1e-6,-1e-9,-1e-6] [--jobs 2]`` flies one case of the bead-count
study (``python -m agents.bead_count``) at each count with its drop speed scaled by ``1 + eps`` for each
``eps`` and prints the peak load [lbf], the peak follower acceleration [g], the time to steady state [s]
and J of every flight, then each count's spread (largest less smallest) of each.

A spread in the time to steady state at one count, from perturbations of 1e-12 that change the
peak load in its twelfth digit, is what that time owes to the last crossing of a band, not to
the bead count: a change between counts smaller than that spread is no evidence either way.
"""

from __future__ import annotations

import argparse

import tether_env as te
from agents import bead_count
from agents.pool import run_tasks

COLUMNS = ("max_tension_lbf", "max_follower_accel_g", "t_steady_s", "objective_J")
"""The metrics printed, in the bead-count study's names (:data:`agents.bead_count.METRICS`)."""


def fly(case: str, law: str, model: str, n_beads: int, perturbation: float) -> dict[str, float]:
    """The metrics of ``case`` at ``n_beads`` with its drop speed times ``1 + perturbation``."""
    scenario = bead_count.with_model(bead_count.case(case), model).replace(n_beads=n_beads)
    scenario = scenario.replace(drop_speed_fps=scenario.drop_speed_fps * (1.0 + perturbation))
    metrics = te.simulate(bead_count.make_law(law, model), scenario).metrics
    return {name: float(metrics[name]) for name in COLUMNS}


def main(argv: list[str] | None = None) -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="validation:2", help="design_point or SET:i, as the study labels them")
    parser.add_argument("--law", default="none", help="a law of the study")
    parser.add_argument("--beads", default="200,400,800", help="bead counts, comma-separated")
    parser.add_argument("--model", choices=sorted(bead_count.MODELS), default="material", help="line model")
    parser.add_argument("--perturbations", default="0,1e-12,1e-9,1e-6,-1e-9,-1e-6",
                        help="relative changes of the drop speed, comma-separated")
    parser.add_argument("--jobs", type=int, default=2, help="flights at once")
    args = parser.parse_args(argv)
    beads = [int(b) for b in args.beads.split(",")]
    perturbations = [float(p) for p in args.perturbations.split(",")]
    tasks = [(args.case, args.law, args.model, n, eps) for n in beads for eps in perturbations]
    rows = run_tasks(fly, tasks, jobs=args.jobs)
    print(f"{args.case}, {args.law}, {args.model}: drop speed times 1 + eps")
    print(f"{'beads':>5} {'eps':>7} {'load [lbf]':>18} {'accel [g]':>18} {'t_steady [s]':>12} {'J':>14}")
    for (_, _, _, n, eps), row in zip(tasks, rows, strict=True):
        print(f"{n:5d} {eps:7.0e} {row['max_tension_lbf']:18.10f} {row['max_follower_accel_g']:18.12f} "
              f"{row['t_steady_s']:12.3f} {row['objective_J']:14.6g}")
    for n in beads:
        group = [row for (_, _, _, count, _), row in zip(tasks, rows, strict=True) if count == n]
        spreads = {name: max(r[name] for r in group) - min(r[name] for r in group) for name in COLUMNS}
        print(f"{n} beads, spread: load {spreads['max_tension_lbf']:.3g} lbf, "
              f"acceleration {spreads['max_follower_accel_g']:.3g} g, time to steady state "
              f"{spreads['t_steady_s']:.3f} s, J {spreads['objective_J']:.3g}")


if __name__ == "__main__":
    main()
