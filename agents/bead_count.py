"""Bead-count study: how the metrics move as the bead chain is refined, and what each count costs.

``python -m agents.bead_count --beads 25,50,100,200,400 --scenarios validation --first 20
--model material --out docs/convergence`` flies every law of :data:`LAWS` on the paper's
design point and on the given scenarios at each bead count, and records, per flight, the
peak tether load, the peak follower acceleration, the time to steady state, J and the wall
time of the episode. Flights run on a local process pool (``--jobs``); each finished flight
is appended to ``<out>/flights_<model>.jsonl`` at once, so an interrupted study resumes where
it stopped, and a later call with more bead counts adds only what is missing.
``<out>/convergence_<model>.md`` and ``.json`` are then remade from every flight on file:

- the change of each metric from one count to the next, its largest over the scenarios;
- each count's J error against the finest count flown for the same law and scenario, by
  law and over every law, beside its wall time per episode.

A law ``LAW:DESIGN@N`` is designed by the study itself at ``N`` beads
(``<out>/designs_<model>.json``) before its flights.

Tests read the same records through :func:`load_flights` and :func:`changes`.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

import tether_env as te
from tether_env.design import design_scenarios
from tether_env.params import MATERIAL_ACCELEROMETER_S, LineModel, Scenario

from .scenarios import scenario_set

COMMAND = "python -m agents.bead_count"
LAWS = (
    "none",
    "lrm",
    "llm",
    "llm:design_point",
    "taper:design_point",
    "taper:distribution",
    "llm:design_point@200",
)
"""The laws flown: no brake, the paper's LRM and LLM, the designs on file, and ``LAW:DESIGN@N``.

``LAW:DESIGN@N`` is the law designed by the study itself at ``N`` beads with the study's
line model (:func:`redesign`): a design is then tuned to a count and a model, and its
flights at the other counts show how far that carries.
"""
METRICS = ("max_tension_lbf", "max_follower_accel_g", "t_steady_s", "objective_J")
"""The metrics compared across counts."""
MODELS = {
    "per_element": (LineModel.per_element, 0.0),
    "material": (LineModel.material, MATERIAL_ACCELEROMETER_S),
    "material_raw_sensor": (LineModel.material, 0.0),
}
"""Line models by name: the :class:`~tether_env.params.LineModel` and the follower accelerometer's time constant [s]."""


def with_model(scenario: Scenario, model: str) -> Scenario:
    """The scenario with a line model of :data:`MODELS`."""
    line_model, time_constant_s = MODELS[model]
    return scenario.replace(
        tether=replace(scenario.tether, model=line_model()),
        follower=replace(scenario.follower, accelerometer_time_constant_s=time_constant_s),
    )


STUDY_DIR = Path(__file__).resolve().parent.parent / "docs" / "convergence"
"""The study's folder in the repository: its flights, designs and tables."""
TOLERANCE = {"max_tension_lbf": 0.01, "max_follower_accel_g": 0.01, "t_steady_s": 0.25, "objective_J": 0.05}
"""Largest change from 400 to 800 beads the model is held to: relative, but seconds for ``t_steady_s``."""


def designs_path(out: Path, model: str) -> Path:
    """Where the study's own designs are kept: ``<out>/designs_<model>.json``."""
    return out / f"designs_{model}.json"


def redesign(name: str, model: str, out: Path) -> te.ReelLaw:
    """The law ``LAW:DESIGN@N``, designed by the study at ``N`` beads with the line model ``model``.

    Nelder-Mead (:func:`tether_env.design`) from the law's default parameters, with the
    design's default budget; made once and kept in :func:`designs_path`.
    """
    spec, beads = name.split("@")
    law, design_name = spec.split(":")
    path = designs_path(out, model)
    saved = json.loads(path.read_text()) if path.exists() else {}
    if name not in saved:
        start = time.perf_counter()
        cases = [with_model(s, model).replace(n_beads=int(beads)) for s in design_scenarios(design_name)]
        result = te.design(law, scenarios=cases)
        saved[name] = {**result.to_json(), "n_beads": int(beads), "wall_time_s": round(time.perf_counter() - start, 1)}
        path.write_text(json.dumps(saved, indent=2) + "\n")
    return te.make_law(law).with_design_parameters(saved[name]["r1"], saved[name]["r2"])


def make_law(name: str, model: str = "material", out: Path | None = None) -> te.ReelLaw:
    """A law of :data:`LAWS`.

    A paper law by name, ``LAW:DESIGN`` from the package's designs, or ``LAW:DESIGN@N`` from
    the study's own designs in ``out`` (:func:`redesign`).
    """
    if "@" in name:
        return redesign(name, model, out if out is not None else STUDY_DIR)
    if ":" in name:
        law, design = name.split(":")
        return te.load_design(law, design)
    return te.make_law(name)


def cases(spec: str, first: int | None) -> list[tuple[str, Scenario]]:
    """The design point and the given scenarios, each with a label (``design_point`` or ``SPEC:i``)."""
    out = [("design_point", Scenario())]
    if spec != "design_point":
        out += [(f"{spec}:{i}", s) for i, s in enumerate(scenario_set(spec, first=first))]
    return out


def case(label: str) -> Scenario:
    """The scenario of one case label of :func:`cases`: ``design_point`` or ``SPEC:i``."""
    spec, _, index = label.partition(":")
    return dict(cases(spec, int(index) + 1 if index else None))[label]


def fly(
    model: str, law: str, label: str, scenario: Scenario, n_beads: int, reel_law: te.ReelLaw | None = None
) -> dict[str, Any]:
    """One flight of law ``law`` (flown as ``reel_law`` if given): its metrics and the wall time of the episode [s]."""
    reel_law = reel_law if reel_law is not None else make_law(law, model)
    start = time.perf_counter()
    metrics = te.simulate(reel_law, with_model(scenario, model).replace(n_beads=n_beads)).metrics
    seconds = time.perf_counter() - start
    return {
        "model": model, "law": law, "case": label, "n_beads": n_beads, "seconds": seconds,
        **{k: float(metrics[k]) for k in METRICS},
    }


def _fly_row(args: tuple[str, str, str, Scenario, int, te.ReelLaw]) -> dict[str, Any]:
    return fly(*args)


def flights_path(out: Path, model: str) -> Path:
    """Where a model's flights are kept: ``<out>/flights_<model>.jsonl``."""
    return out / f"flights_{model}.jsonl"


def load_flights(path: Path) -> dict[tuple[str, str, int], dict[str, Any]]:
    """The flights on file, keyed by (law, case, bead count)."""
    rows: dict[tuple[str, str, int], dict[str, Any]] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                rows[(row["law"], row["case"], int(row["n_beads"]))] = row
    return rows


def run(
    model: str, beads: Sequence[int], spec: str, first: int | None, out: Path, jobs: int, laws: Sequence[str] = LAWS
) -> None:
    """Fly every missing (law, case, count) and append each flight as it finishes."""
    out.mkdir(parents=True, exist_ok=True)
    path = flights_path(out, model)
    done = load_flights(path)
    reel_laws = {law: make_law(law, model, out) for law in laws}
    # the costliest flights first, so that the pool's last minutes are not one long flight
    todo = [
        (model, law, label, scenario, n, reel_laws[law])
        for n in sorted(beads, reverse=True)
        for label, scenario in cases(spec, first)
        for law in laws
        if (law, label, n) not in done
    ]
    print(f"{len(todo)} flights to fly ({len(done)} on file)", flush=True)
    with path.open("a") as sink, ProcessPoolExecutor(max_workers=jobs) as pool:
        for row in pool.map(_fly_row, todo):
            sink.write(json.dumps(row) + "\n")
            sink.flush()
            print(f"{row['law']:<20} {row['case']:<14} {row['n_beads']:>4} beads  "
                  f"{row['max_tension_lbf']:8.1f} lbf  J {row['objective_J']:.4g}  {row['seconds']:.1f} s", flush=True)


def change(metric: str, coarse: float, fine: float) -> float:
    """The change of a metric from one count to the next: relative, but in seconds for ``t_steady_s``."""
    if metric == "t_steady_s":
        return abs(fine - coarse)
    return abs(fine - coarse) / abs(fine) if fine else (0.0 if coarse == fine else math.inf)


def changes(rows: dict[tuple[str, str, int], dict[str, Any]], law: str, coarse: int, fine: int) -> dict[str, Any]:
    """The largest change of each metric from ``coarse`` to ``fine`` beads over the cases both have, and where."""
    have = [{c for (w, c, n) in rows if w == law and n == count} for count in (coarse, fine)]
    labels = sorted(have[0] & have[1])
    out: dict[str, Any] = {"cases": len(labels)}
    for metric in METRICS:
        worst = (-1.0, "")
        for label in labels:
            d = change(metric, rows[(law, label, coarse)][metric], rows[(law, label, fine)][metric])
            worst = max(worst, (d, label))
        out[metric] = worst[0]
        out[f"{metric}_case"] = worst[1]
    return out


def summary(rows: dict[tuple[str, str, int], dict[str, Any]]) -> dict[str, Any]:
    """Changes between successive counts, and each count's J error against the finest and time per episode."""
    beads = sorted({n for (_, _, n) in rows})
    laws = [law for law in LAWS if any(w == law for (w, _, _) in rows)]
    out: dict[str, Any] = {"beads": beads, "laws": laws, "changes": {}, "cost": {}}
    for law in laws:
        out["changes"][law] = {f"{a}-{b}": changes(rows, law, a, b) for a, b in itertools.pairwise(beads)}
    # each count's J error against the finest count flown for the same law and scenario
    finest = {(w, c): max(m for (w2, c2, m) in rows if (w2, c2) == (w, c)) for (w, c, _) in rows}
    for n in beads:
        errors: dict[str, list[float]] = {law: [] for law in laws}
        for (w, c, m), row in rows.items():
            if m == n and c != "design_point" and finest[(w, c)] > n:
                errors[w].append(change("objective_J", row["objective_J"], rows[(w, c, finest[(w, c)])]["objective_J"]))
        every = [e for law in laws for e in errors[law]]
        seconds = [r["seconds"] for (w, c, m), r in rows.items() if m == n and c != "design_point"]
        out["cost"][str(n)] = {
            "mean_J_error": float(np.mean(every)) if every else None,
            "max_J_error": float(np.max(every)) if every else None,
            "flights": len(every),
            "mean_J_error_by_law": {law: float(np.mean(e)) for law, e in errors.items() if e},
            "seconds_per_episode": float(np.mean(seconds)) if seconds else None,
        }
    return out


def markdown(model: str, rows: dict[tuple[str, str, int], dict[str, Any]], stats: dict[str, Any]) -> str:
    """The study's tables in Markdown."""
    beads = stats["beads"]
    lines = [f"Line model `{model}`; made by `{COMMAND} --model {model}`.", ""]
    lines += ["**At the design point**: peak load lbf / peak follower acceleration g / time to steady state s / J", ""]
    lines += ["| law | " + " | ".join(str(n) for n in beads) + " |", "| --- |" + " --- |" * len(beads)]
    for law in stats["laws"]:
        cells = []
        for n in beads:
            r = rows.get((law, "design_point", n))
            cells.append("" if r is None else " / ".join((
                f"{r['max_tension_lbf']:.0f}", f"{r['max_follower_accel_g']:.1f}",
                f"{r['t_steady_s']:.2f}", f"{r['objective_J']:.4g}",
            )))
        lines.append(f"| {law} | " + " | ".join(cells) + " |")
    lines += ["", "**Largest change over the cases** (design point and scenarios): load % / acceleration % / "
              "time to steady state s / J %", ""]
    pairs = list(itertools.pairwise(beads))
    lines += ["| law | " + " | ".join(f"{a} to {b}" for a, b in pairs) + " |", "| --- |" + " --- |" * len(pairs)]
    for law in stats["laws"]:
        cells = []
        for a, b in pairs:
            c = stats["changes"][law][f"{a}-{b}"]
            if not c["cases"]:
                cells.append("")
                continue
            cells.append(
                f"{100 * c['max_tension_lbf']:.2f} / {100 * c['max_follower_accel_g']:.2f} / "
                f"{c['t_steady_s']:.2f} / {100 * c['objective_J']:.2f} ({c['cases']})"
            )
        lines.append(f"| {law} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "**J error against the finest count flown, over the scenarios, and cost**: mean J error % "
        "of each law, then of every flight, its largest, and the seconds per episode",
        "",
    ]
    lines += ["| beads | " + " | ".join(stats["laws"]) + " | every law | largest | flights | seconds per episode |"]
    lines += ["| --- |" + " --- |" * (len(stats["laws"]) + 4)]

    def percent(value: float | None) -> str:
        return "" if value is None else f"{100 * value:.2f}"

    for n in beads:
        c = stats["cost"][str(n)]
        by_law = [percent(c["mean_J_error_by_law"].get(law)) for law in stats["laws"]]
        sec = "" if c["seconds_per_episode"] is None else f"{c['seconds_per_episode']:.2f}"
        cells = [*by_law, percent(c["mean_J_error"]), percent(c["max_J_error"]), str(c["flights"]), sec]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def report(model: str, out: Path) -> dict[str, Any]:
    """Remake ``convergence_<model>.md`` and ``.json`` from every flight on file."""
    rows = load_flights(flights_path(out, model))
    stats = summary(rows)
    (out / f"convergence_{model}.json").write_text(json.dumps(stats, indent=2) + "\n")
    (out / f"convergence_{model}.md").write_text(markdown(model, rows, stats))
    return stats


def main(argv: Sequence[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(prog=COMMAND, description=__doc__.splitlines()[0])
    parser.add_argument("--beads", default="25,50,100,200,400", help="bead counts, comma-separated")
    parser.add_argument("--scenarios", default="validation", help="scenario set beside the design point")
    parser.add_argument("--first", type=int, default=20, help="its first this many scenarios")
    parser.add_argument("--laws", default=",".join(LAWS), help="laws, comma-separated, from " + ", ".join(LAWS))
    parser.add_argument("--model", choices=sorted(MODELS), default="material", help="line model")
    parser.add_argument("--out", type=Path, default=STUDY_DIR, help="folder of the flights and tables")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="processes")
    parser.add_argument("--report-only", action="store_true", help="remake the tables from the flights on file")
    args = parser.parse_args(argv)
    try:
        beads = [int(b) for b in args.beads.split(",")]
        for n in beads:
            te.Scenario(n_beads=n)
        laws = args.laws.split(",")
        unknown = sorted(set(laws) - set(LAWS))
        if unknown:
            raise ValueError(f"laws must be among {list(LAWS)}, got {unknown}")
        if args.jobs < 1:
            raise ValueError(f"jobs must be >= 1, got {args.jobs}")
        if not args.report_only:
            run(args.model, beads, args.scenarios, args.first, args.out, args.jobs, laws)
    except ValueError as error:
        print(f"{COMMAND}: {error}", file=sys.stderr)
        return 2
    report(args.model, args.out)
    print((args.out / f"convergence_{args.model}.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
