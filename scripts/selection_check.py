"""How far each seed's kept model carries: its mean J on validation scenarios no evaluation flew.

``python scripts/selection_check.py STUDY [STUDY ...] [--skip K] [--count N] [--max-action-change D ...] [--jobs 2]
[--json FILE]``

A run keeps the checkpoint with the lowest mean J on the first ``--eval-episodes`` validation
scenarios. A choice made on a few heavy-tailed scenarios can pick a checkpoint that is
lucky on them. Each seed's kept model of each study (:mod:`agents.seeds` folders) flies the
validation scenarios from ``--skip`` on (by default past the largest ``--eval-episodes`` of the
studies' runs, so that no study saw them), beside the distribution-wide taper. Printed: each
seed's mean J, and each study's mean and IQM over seeds with 95 % stratified-bootstrap
intervals (``rliable``), its median and worst seed; then, from each run's own record, how
many of its evaluations were below the taper on the scenarios they flew and the highest
mean J of any. ``--max-action-change D`` also flies each kept model with its action moved at
most ``D`` per step (``slew:D:MODEL``, :mod:`agents.slew`), as a study of its own. Validation
only: never the test set.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from agents.evaluate import episode_J
from agents.report import YARDSTICK
from agents.robustness import PolicyEntry, fly_all
from agents.scenarios import scenario_set
from agents.seeds import interval_estimates, kept_models
from agents.slew import slew_prefix


def evaluated_scenarios(study: Path) -> int:
    """The most scenarios any run of a study evaluated on (its ``--eval-episodes``)."""
    counts = [len(json.loads(f.read_text())["scenarios"]) for f in study.glob("seed_*/*/*/evaluations.json")]
    if not counts:
        raise SystemExit(f"no seed_*/<algo>/<env>_1/evaluations.json under {study}")
    return max(counts)


def evaluation_record(study: Path) -> str:
    """How many evaluations of a study's runs were below the taper on their own scenarios, and the highest mean J."""
    below = total = 0
    highest = (-np.inf, "")
    for file in sorted(study.glob("seed_*/*/*/evaluations.json")):
        record = json.loads(file.read_text())
        taper = float(np.mean(record["baselines"][YARDSTICK]["objective_J"]))
        seed = file.relative_to(study).parts[0]
        for evaluation in record["evaluations"]:
            total += 1
            below += evaluation["objective_J_mean"] < taper
            highest = max(highest, (evaluation["objective_J_mean"], f"{seed} at {evaluation['timesteps']} steps"))
    return (f"{below} of {total} evaluations below {YARDSTICK} on their scenarios; "
            f"highest mean J {highest[0]:.4g} ({highest[1]})")


def main(argv: list[str] | None = None) -> int:
    """Fly and print (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("studies", type=Path, nargs="+", help="folders of agents.seeds studies")
    parser.add_argument("--skip", type=int, default=None,
                        help="validation scenarios left out from the start (default: the most any run evaluated on)")
    parser.add_argument("--count", type=int, default=None, help="fly only this many scenarios after --skip")
    parser.add_argument("--max-action-change", type=float, nargs="*", default=[],
                        help="also fly each kept model with this slew limit (one study per value)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--json", type=Path, default=None, help="save each policy's J per scenario here")
    args = parser.parse_args(argv)
    skip = args.skip if args.skip is not None else max(evaluated_scenarios(s) for s in args.studies)
    scenarios = scenario_set("validation")[skip:]
    scenarios = scenarios if args.count is None else scenarios[:args.count]
    if not scenarios:
        raise SystemExit(f"--skip {skip} leaves no validation scenario")
    prefixes = ["", *(slew_prefix(d) for d in args.max_action_change)]
    studies = {f"{prefix}{study}": (prefix, study) for prefix in prefixes for study in args.studies}
    entries = [PolicyEntry(YARDSTICK, YARDSTICK)]
    for name, (prefix, study) in studies.items():
        entries += [PolicyEntry(f"{name}/{seed}", f"{prefix}{model}") for seed, model in kept_models(study)]
    flown = fly_all(entries, scenarios, jobs=args.jobs)
    scores = {e.label: np.array([episode_J(x) for x in f]) for e, f in zip(entries, flown, strict=True)}
    print(f"validation scenarios {skip + 1}-{skip + len(scenarios)} ({len(scenarios)}); "
          f"{YARDSTICK}: mean J {scores[YARDSTICK].mean():.4g}")
    for name, (_, study) in studies.items():
        rows = np.array([v for k, v in scores.items() if k.startswith(f"{name}/")])
        est = interval_estimates(rows)
        per_seed = rows.mean(axis=1)
        print(f"{name}: mean J {est['mean']['value']:.4g} ({est['mean']['low']:.4g}-{est['mean']['high']:.4g}), "
              f"IQM {est['iqm']['value']:.4g} ({est['iqm']['low']:.4g}-{est['iqm']['high']:.4g}), "
              f"median seed {np.median(per_seed):.4g}, worst seed {per_seed.max():.4g}; seeds "
              + ", ".join(f"{m:.4g}" for m in per_seed))
        print(f"  {evaluation_record(study)}")
    if args.json:
        record = {"skip": skip, "count": len(scenarios), "J": {k: v.tolist() for k, v in scores.items()}}
        args.json.write_text(json.dumps(record, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
