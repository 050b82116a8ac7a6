"""The best brake found by search for a known scenario: an oracle bound for learned brakes.

``python -m agents.oracle --scenarios test --first 50 [--evals 300] [--design-evals 60]
[--n-beads 100] [--jobs 2] [--ray ADDRESS] [--out docs/oracle]``

For each scenario, knowing it (which no brake in flight does):

(a) **each fixed law redesigned for it**: the LLM, the LRM and the taper, each by
    Nelder-Mead (:func:`tether_env.design.design`) from its distribution-wide design, with
    ``--design-evals`` simulations each;
(b) **a free-form passive brake optimised for it by CMA-ES** (``cma``): a
    :class:`~tether_env.laws.ProfileBrake`, a brake force and a pay-out rate limit, each a
    profile over the line paid out with :data:`~tether_env.laws.PROFILE_KNOTS` knots (the
    rate limit's square piecewise linear, so the taper's constant deceleration is exact),
    acting at the physics rate. The search runs on ``log10 J`` in box-scaled parameters
    (force 0-:data:`FORCE_MAX_LBF` lbf, rate 0-:data:`RATE_MAX_FPS` ft/s), starts from the
    best law of (a) as a profile and flies ``--evals`` simulations.

The oracle is the better of (a) and (b) on each scenario: the best brake the search found,
not a proof of optimality, so a learned brake may beat it. ``OUT/oracle.json`` holds, per
scenario, its conditions, each law's redesigned J and parameters, the profile's J, knots
and evaluations, and the oracle's J; ``OUT/oracle.md`` a summary. The scenarios are tasks of
:func:`agents.pool.run_tasks` (a local pool, or a Ray cluster with ``--ray``). Each finished
scenario is appended to ``OUT/oracle.partial.jsonl`` at once, so a run that is cut off
resumes where it stopped when started again with the same settings; the file is removed
when every scenario is done.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tether_env.design import design, load_design
from tether_env.laws import PROFILE_KNOTS, ProfileBrake, ReelLaw, TaperedRateLimit
from tether_env.metrics import DIVERGED_J
from tether_env.params import Scenario
from tether_env.provenance import command_line
from tether_env.simulate import SimulationDivergedError, simulate

from .evaluate import scenario_conditions
from .pool import check_jobs, run_tasks
from .scenarios import scenario_set

FIXED_LAWS = ("llm", "lrm", "taper")
"""The fixed laws redesigned per scenario, each from its distribution-wide design."""
FORCE_MAX_LBF = 3000.0
"""Upper bound of the profile's brake force at a knot [lbf]."""
RATE_MAX_FPS = 800.0
"""Upper bound of the profile's rate limit at a knot [ft/s] (above any drop speed's pay-out)."""
SEARCH_STEP = 0.05
"""CMA-ES's initial step in the box-scaled rate limits (40 ft/s)."""
FORCE_STEP = 0.01
"""Its initial step in the box-scaled forces (30 lbf): J is sharper in the force."""
OUT_DIR = Path("docs/oracle")


def profile_J(law: ReelLaw, scenario: Scenario) -> float:
    """J of a passive law on a scenario; :data:`DIVERGED_J` if the flight diverges."""
    try:
        return float(simulate(law, scenario).metrics["objective_J"])
    except SimulationDivergedError:
        return DIVERGED_J


def to_profile(x: np.ndarray) -> ProfileBrake:
    """A profile brake from CMA-ES's box-scaled parameters in [0, 1] (forces, then rates)."""
    x = np.clip(x, 0.0, 1.0)
    return ProfileBrake(force_knots_lbf=tuple(FORCE_MAX_LBF * x[:PROFILE_KNOTS]),
                        rate_knots_fps=tuple(RATE_MAX_FPS * x[PROFILE_KNOTS:]))


def from_profile(law: ProfileBrake) -> np.ndarray:
    """The box-scaled parameters of a profile brake (with a rate limit)."""
    assert law.rate_knots_fps is not None
    return np.clip(np.concatenate([np.asarray(law.force_knots_lbf) / FORCE_MAX_LBF,
                                   np.asarray(law.rate_knots_fps) / RATE_MAX_FPS]), 0.0, 1.0)


def search_profile(scenario: Scenario, start: ProfileBrake, evals: int, seed: int) -> dict[str, Any]:
    """CMA-ES over a profile brake for one scenario, ``evals`` simulations; the best found."""
    import cma

    options = {"bounds": [0.0, 1.0], "maxfevals": evals, "seed": seed + 1, "verbose": -9, "tolfun": 1e-9,
               "tolx": 1e-6, "CMA_stds": [FORCE_STEP / SEARCH_STEP] * PROFILE_KNOTS + [1.0] * PROFILE_KNOTS}
    x0 = from_profile(start)
    strategy = cma.CMAEvolutionStrategy(x0, SEARCH_STEP, options)
    best_j, best_x, count = profile_J(to_profile(x0), scenario), x0, 1  # the start is a candidate too
    while not strategy.stop() and count < evals:
        xs = strategy.ask()
        js = [profile_J(to_profile(np.asarray(x)), scenario) for x in xs]
        count += len(xs)
        strategy.tell(xs, [math.log10(max(j, 1e-300)) for j in js])
        k = int(np.argmin(js))
        if js[k] < best_j:
            best_j, best_x = js[k], np.asarray(xs[k])
    law = to_profile(best_x)
    return {"objective_J": best_j, "evaluations": count, "force_knots_lbf": list(law.force_knots_lbf),
            "rate_knots_fps": list(law.rate_knots_fps or ())}


def oracle_scenario(scenario: Scenario, evals: int, design_evals: int, seed: int) -> dict[str, Any]:
    """Everything :mod:`agents.oracle` finds for one scenario (a pool task)."""
    t0 = time.perf_counter()
    laws: dict[str, Any] = {}
    for name in FIXED_LAWS:
        result = design(load_design(name, "distribution"), scenario, max_evaluations=design_evals)
        laws[name] = {"objective_J": result.objective_J, "r1": result.law.design_parameters[0],
                      "r2": result.law.design_parameters[1], "evaluations": result.n_evaluations,
                      "law": result.law}
    best_fixed = min(laws, key=lambda k: laws[k]["objective_J"])
    taper = laws["taper"]["law"]
    assert isinstance(taper, TaperedRateLimit)
    start = ProfileBrake.from_taper(taper, scenario.tether.length_ft)
    profile = search_profile(scenario, start, evals, seed) if evals > 0 else None
    for entry in laws.values():
        del entry["law"]
    fixed_j = laws[best_fixed]["objective_J"]
    oracle_j = min(fixed_j, profile["objective_J"]) if profile is not None else fixed_j
    return {
        "scenario": scenario_conditions(scenario),
        "laws": laws,
        "best_fixed_law": best_fixed,
        "profile": profile,
        "oracle_J": oracle_j,
        "oracle": "profile" if profile is not None and profile["objective_J"] < fixed_j else best_fixed,
        "evaluations": sum(e["evaluations"] for e in laws.values()) + (profile["evaluations"] if profile else 0),
        "wall_time_s": round(time.perf_counter() - t0, 1),
    }


def summary_markdown(record: dict[str, Any]) -> str:
    """The per-scenario table and the means."""
    rows = record["scenarios"]
    lines = [f"Oracle on {len(rows)} scenarios of `{record['scenarios_spec']}` ({record['n_beads']} beads; "
             f"CMA-ES {record['evals']} simulations, Nelder-Mead {record['design_evals']} per law)", "",
             "| # | LLM | LRM | taper | profile (CMA-ES) | oracle | simulations |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for i, row in enumerate(rows):
        profile = row["profile"]["objective_J"] if row["profile"] else float("nan")
        lines.append(f"| {i} | " + " | ".join(f"{row['laws'][k]['objective_J']:.4g}" for k in FIXED_LAWS)
                     + f" | {profile:.4g} | {row['oracle_J']:.4g} | {row['evaluations']} |")
    js = [r["oracle_J"] for r in rows]
    lines += ["", f"Mean oracle J {np.mean(js):.4g}, median {np.median(js):.4g}, worst {np.max(js):.4g}; "
              f"the profile is the oracle on {sum(r['oracle'] == 'profile' for r in rows)} of {len(rows)}."]
    return "\n".join(lines) + "\n"


def finished_rows(partial: Path, settings: dict[str, Any]) -> dict[int, dict[str, Any]]:
    """The scenarios a cut-off run with these settings finished, by index (none if no file).

    Raises ``ValueError`` if the file holds a run with other settings.
    """
    rows: dict[int, dict[str, Any]] = {}
    if not partial.exists():
        return rows
    for line in partial.read_text().splitlines():
        if not line.strip():
            continue
        entry = json.loads(line)
        if entry["settings"] != settings:
            raise ValueError(f"{partial} holds a cut-off run with settings {entry['settings']}, not {settings}: "
                             "delete it or choose another --out")
        rows[int(entry["index"])] = entry["row"]
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m agents.oracle", description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default="test", help="scenario set (agents.scenarios; default test)")
    parser.add_argument("--first", type=int, default=50, help="the first K scenarios of the set (default 50)")
    parser.add_argument("--evals", type=int, default=300, help="CMA-ES simulations per scenario (default 300)")
    parser.add_argument("--design-evals", type=int, default=60, help="Nelder-Mead simulations per law (default 60)")
    parser.add_argument("--n-beads", type=int, default=100, help="tether beads (default 100)")
    parser.add_argument("--jobs", type=int, default=2, help="scenarios searched at once (default 2)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS", help="search on this Ray cluster")
    parser.add_argument("--seed", type=int, default=0, help="CMA-ES seed (scenario i uses seed + i)")
    parser.add_argument("--out", type=Path, default=OUT_DIR, help=f"output folder (default {OUT_DIR})")
    args = parser.parse_args(argv)
    check_jobs(args.jobs)
    if args.evals < 0 or args.design_evals < 1:
        raise ValueError(f"--evals must be >= 0 and --design-evals >= 1, got {args.evals}, {args.design_evals}")
    cases = scenario_set(args.scenarios, first=args.first, n_beads=args.n_beads)
    t0 = time.perf_counter()
    settings = {"scenarios_spec": args.scenarios, "n_beads": args.n_beads, "evals": args.evals,
                "design_evals": args.design_evals, "seed": args.seed}
    args.out.mkdir(parents=True, exist_ok=True)
    partial = args.out / "oracle.partial.jsonl"
    rows = finished_rows(partial, settings)
    todo = [i for i in range(len(cases)) if i not in rows]
    tasks = [(cases[i], args.evals, args.design_evals, args.seed + i) for i in todo]

    def keep(k: int, row: dict[str, Any]) -> None:
        rows[todo[k]] = row
        with partial.open("a") as f:
            f.write(json.dumps({"index": todo[k], "settings": settings, "row": row}) + "\n")

    run_tasks(oracle_scenario, tasks, jobs=args.jobs, address=args.ray, on_result=keep)
    record = {"command": command_line("agents.oracle", argv),
              **settings, "wall_time_s": round(time.perf_counter() - t0, 1),
              "resumed_scenarios": len(cases) - len(todo), "scenarios": [rows[i] for i in range(len(cases))]}
    (args.out / "oracle.json").write_text(json.dumps(record, indent=1) + "\n")
    partial.unlink(missing_ok=True)
    (args.out / "oracle.md").write_text(summary_markdown(record))
    print(summary_markdown(record), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
