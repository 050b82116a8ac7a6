"""The distribution-wide taper with its deceleration scheduled on the scenario's conditions, searched by CMA-ES.

``python scripts/scheduled_taper.py [--train-size 48] [--n-beads 25] [--evals 240] [--popsize 8]
[--seed 1] [--rate-cap] [--jobs 2] [--json PATH]`` gauges what knowing the scenario is worth to a
passive law. The taper's R1 [ft/s^2] becomes ``R1 exp(w . f)``, with ``f = (1, log(m / m0),
log(v / v0), log(d / d0), log(EA / EA0))`` of the mass ratio, drop speed, drag ratio and stiffness
over the geometric centres of their training ranges (:class:`~tether_env.params.ScenarioRanges`);
with ``--rate-cap`` the cap R2 [ft/s] gets a schedule of its own, ``R2 exp(u . f)``. ``w`` (and ``u``)
minimise the mean J over the first ``--train-size`` scenarios of the distribution design's draw
(:func:`tether_env.design.design_scenarios`: its 24 and the draws after them) at ``--n-beads``, by
CMA-ES (``cma``) from zero, the taper itself, with a step of 0.3. The schedule found is then flown,
beside the taper, on the 200 validation scenarios at 100 beads, the count of every evaluation; the
command prints the mean J over scenarios 1-200 and 51-200 (those the residual's checkpoints were
not chosen on) and the share of scenarios where it beats the taper.

The schedule sees the conditions, as the residual's privileged variant does: a bound on what
a policy that identifies them could get from the taper's shape, not a sensors-only brake.
Written here because it is a five- or ten-parameter policy search over pinned scenarios, which
none of the RL libraries frames; CMA-ES is the ``cma`` package's, as in :mod:`agents.oracle`.
"""

from __future__ import annotations

import argparse
import json
import math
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

STEP = 0.3
"""CMA-ES's initial step in each weight [-]: a third of an e-fold of R1."""
CLIP = 5.0
"""Largest ``|w . f|`` applied [-], so that no weight drives R1 past e^5 times the taper's."""


def features(scenario: Scenario) -> np.ndarray:
    """``f`` of the module docstring: 1 and the log of each condition over its range's geometric centre."""
    ranges = ScenarioRanges()

    def centre(pair: tuple[float, float]) -> float:
        return math.sqrt(pair[0] * pair[1])

    return np.array([
        1.0,
        math.log(scenario.mass_ratio / centre(ranges.mass_ratio)),
        math.log(scenario.drop_speed_fps / centre(ranges.drop_speed_fps)),
        math.log(scenario.drag_ratio / centre(ranges.drag_ratio)),
        math.log(scenario.tether_stiffness_lbf / (Scenario().tether_stiffness_lbf * centre(ranges.stiffness_factor))),
    ])


def scheduled_law(weights: np.ndarray, scenario: Scenario) -> te.ReelLaw:
    """The taper with R1 (and, given ten weights, R2) scheduled on ``scenario``'s conditions."""
    taper = te.load_design("taper", "distribution")
    f = features(scenario)
    r1 = taper.r1 * math.exp(float(np.clip(f @ weights[:5], -CLIP, CLIP)))
    r2 = taper.r2 * math.exp(float(np.clip(f @ weights[5:], -CLIP, CLIP))) if len(weights) > 5 else taper.r2
    return replace(taper, r1=r1, r2=min(r2, 1e4))


def fly(weights: np.ndarray, scenario: Scenario) -> float:
    """J of the scheduled taper on ``scenario``; a flight with no metrics counts as 1e30."""
    metrics = te.simulate(scheduled_law(weights, scenario), scenario).metrics
    return float(metrics["objective_J"]) if metrics is not None else 1e30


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
    record = {"command": " ".join(["python scripts/scheduled_taper.py", *given]), "weights": weights.tolist(),
              "search_mean_J": math.exp(es.result.fbest) if found else taper_train, "taper_search_mean_J": taper_train,
              "validation_J": scheduled.tolist(), "taper_validation_J": taper.tolist()}
    if args.json is not None:
        args.json.write_text(json.dumps(record, indent=1) + "\n")
    return record


if __name__ == "__main__":
    main()
