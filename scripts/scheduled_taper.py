"""The distribution-wide taper with its deceleration scheduled on the scenario's conditions, searched by CMA-ES.

``python scripts/scheduled_taper.py [--train-size 48] [--n-beads 25] [--evals 240] [--popsize 8]
[--seed 1] [--rate-cap] [--jobs 2] [--json PATH] [--design-json PATH]`` gauges what knowing the
scenario is worth to a passive law. The taper's R1 [ft/s^2] becomes ``R1 exp(w . f)``, with ``f = (1, log(m / m0),
log(v / v0), log(d / d0), log(EA / EA0))`` of the mass ratio, drop speed, drag ratio and stiffness
over the geometric centres of their training ranges (:class:`~tether_env.params.ScenarioRanges`);
with ``--rate-cap`` the cap R2 [ft/s] gets a schedule of its own, ``R2 exp(u . f)``. ``w`` (and ``u``)
minimise the mean J over the first ``--train-size`` scenarios of the distribution design's draw
(:func:`tether_env.design.design_scenarios`: its 24 and the draws after them) at ``--n-beads``, by
CMA-ES (``cma``) from zero, the taper itself, with a step of 0.3. The schedule found is then flown,
beside the taper, on the 200 validation scenarios at 100 beads, the count of every evaluation; the
command prints the mean J over scenarios 1-200 and 51-200 (those the residual's checkpoints were
not chosen on) and the share of scenarios where it beats the taper.

With ``--design-json`` the R1 schedule is saved as the package's ``"taper:scheduled"``
(:class:`tether_env.ScheduledLaw`; the features are :func:`tether_env.schedule.condition_features`).

The schedule sees the conditions, as the residual's privileged variant does: a bound on what
a policy that identifies them could get from the taper's shape, not a sensors-only brake.
Written here because it is a five- or ten-parameter policy search over pinned scenarios, which
none of the RL libraries frames; CMA-ES is the ``cma`` package's, as in :mod:`agents.oracle`.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
from dataclasses import replace
from pathlib import Path

import cma
import numpy as np

import tether_env as te
from agents.pool import run_tasks
from agents.scenarios import scenario_set
from tether_env.design import DISTRIBUTION_SEED
from tether_env.params import Scenario, ScenarioRanges
from tether_env.schedule import FEATURES, schedule_factor

STEP = 0.3
"""CMA-ES's initial step in each weight [-]: a third of an e-fold of R1."""
RATE_CAP_MAX_FPS = 1e4
"""Largest cap R2 a ``--rate-cap`` schedule gives [ft/s]: the taper's own bound on R2."""


def scheduled_law(weights: np.ndarray, scenario: Scenario) -> te.ReelLaw:
    """The taper with R1 (and, given ten weights, R2) scheduled on ``scenario``'s conditions."""
    taper = te.load_design("taper", "distribution")
    law = te.ScheduledLaw(taper, {"r1": tuple(weights[:5])}).law_for(scenario)
    if len(weights) == 5:
        return law
    r2 = taper.r2 * schedule_factor(scenario, weights[5:])
    return replace(law, r2=min(r2, RATE_CAP_MAX_FPS))


def fly(weights: np.ndarray, scenario: Scenario) -> float:
    """J of the scheduled taper on ``scenario``; a flight with no metrics counts as 1e30."""
    metrics = te.simulate(scheduled_law(weights, scenario), scenario).metrics
    return float(metrics["objective_J"]) if metrics is not None else 1e30


def design_command(given: list[str]) -> str:
    """The command that remakes a design: ``given`` less ``--json`` and ``--jobs``, which do not change it."""
    kept, skip = [], False
    for arg in given:
        if skip:
            skip = False
        elif arg in ("--json", "--jobs"):
            skip = True
        elif not arg.startswith(("--json=", "--jobs=")):
            kept.append(arg)
    return shlex.join(["python", "scripts/scheduled_taper.py", *kept])


def main(argv: list[str] | None = None) -> dict:
    """Command line (see the module docstring); returns what ``--json`` writes."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train-size", type=int, default=48, help="scenarios of the design draw to search on")
    parser.add_argument("--n-beads", type=int, default=25, help="bead count of the search")
    parser.add_argument("--evals", type=int, default=240, help="CMA-ES candidates, each a mean over the scenarios")
    parser.add_argument("--popsize", type=int, default=8, help="CMA-ES candidates a generation")
    parser.add_argument("--seed", type=int, default=1, help="CMA-ES seed")
    parser.add_argument("--rate-cap", action="store_true", help="schedule the cap R2 as well (ten weights)")
    parser.add_argument("--validation-first", type=int, default=None, help="the first K validation scenarios (all)")
    parser.add_argument("--jobs", type=int, default=2, help="flights at once")
    parser.add_argument("--json", type=Path, help="write the weights and every J here")
    parser.add_argument("--design-json", type=Path,
                        help="write the R1 schedule as a package design (tether_env/data/designs/taper_scheduled.json)")
    args = parser.parse_args(argv)
    given = list(sys.argv[1:] if argv is None else argv)
    train = ScenarioRanges().draw(args.train_size, DISTRIBUTION_SEED, Scenario(n_beads=args.n_beads))
    dim = 10 if args.rate_cap else 5
    start = np.zeros(dim)
    taper_train = float(np.mean(run_tasks(fly, [(start, s) for s in train], jobs=args.jobs)))
    print(f"taper:distribution on the {len(train)} search scenarios at {args.n_beads} beads: mean J {taper_train:.4f}")
    es = cma.CMAEvolutionStrategy(start, STEP, {"seed": args.seed, "popsize": args.popsize,
                                                "maxfevals": args.evals, "verbose": -9})
    while not es.stop():
        candidates = es.ask()
        js = run_tasks(fly, [(np.asarray(x), s) for x in candidates for s in train], jobs=args.jobs)
        means = [float(np.mean(js[i * len(train):(i + 1) * len(train)])) for i in range(len(candidates))]
        es.tell(candidates, [math.log(m) for m in means])
        print(f"{es.countevals:4d} candidates: best mean J {math.exp(es.result.fbest):.4f}", flush=True)
    found = es.result.fbest < math.log(taper_train)
    weights = np.asarray(es.result.xbest) if found else start  # the search keeps the taper unless it beats it
    validation = scenario_set("validation", first=args.validation_first, n_beads=100)
    flights = run_tasks(fly, [(w, s) for w in (weights, start) for s in validation], jobs=args.jobs)
    scheduled, taper = np.array(flights[:len(validation)]), np.array(flights[len(validation):])
    print(f"weights w (1, mass ratio, drop speed, drag ratio, stiffness): {np.round(weights[:5], 3).tolist()}")
    if args.rate_cap:
        print(f"weights u of R2: {np.round(weights[5:], 3).tolist()}")
    for label, part in ((f"1-{len(validation)}", slice(None)), (f"51-{len(validation)}", slice(50, None))):
        if len(scheduled[part]):
            print(f"validation {label}: scheduled {scheduled[part].mean():.4f}, taper {taper[part].mean():.4f}")
    print(f"the scheduled taper beats the taper on {np.mean(scheduled < taper):.0%} of the validation scenarios")
    record = {"command": shlex.join(["python", "scripts/scheduled_taper.py", *given]), "weights": weights.tolist(),
              "search_mean_J": math.exp(es.result.fbest) if found else taper_train, "taper_search_mean_J": taper_train,
              "validation_J": scheduled.tolist(), "taper_validation_J": taper.tolist()}
    if args.json is not None:
        args.json.write_text(json.dumps(record, indent=1) + "\n")
    if args.design_json is not None:
        if args.rate_cap:
            raise SystemExit("--design-json: the package's schedule is of R1 alone; leave out --rate-cap")
        design = {"base_design": "taper:distribution", "features": list(FEATURES), "weights": {"r1": weights.tolist()},
                  "search_mean_J": record["search_mean_J"], "n_search_scenarios": len(train),
                  "search_n_beads": args.n_beads, "command": design_command(given)}
        args.design_json.write_text(json.dumps(design, indent=1) + "\n")
    return record


if __name__ == "__main__":
    main()
