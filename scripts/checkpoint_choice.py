"""Each seed's checkpoint chosen again, on more validation scenarios or by another statistic, and how far it carries.

``python scripts/checkpoint_choice.py STUDY [STUDY ...] --every 5 [--from STEPS] [--choose-on 50] [--skip 50]
[--by mean|iqm] [--jobs 2] [--json FILE]``

A run keeps the evaluation with the lowest mean J on the first 20 validation scenarios
(``--eval-episodes``), one of every evaluation it made. This tries the other choice: the
candidates are every ``--every``-th evaluation of each seed's run (the first study's, from
``--from`` steps on), each flown from its checkpoint (``rl_model_<steps>_steps.zip`` with its
statistics, found in the seed's run folder of any STUDY, e.g. a run and the one it was
resumed from) on the first ``--choose-on`` validation scenarios; the lowest mean J there is
chosen, or with ``--by iqm`` the lowest interquartile mean (rliable's, the mean of the
middle half of the scenarios' J, which one scenario's snatch does not sway). For comparison,
the same candidates chosen by the same statistic on the run's own first 20 (from its record,
nothing flown). Both choices, and the run's kept model, then fly validation scenarios
``--skip`` + 1 on (none of them chose on those), and each choice's mean and IQM over seeds
with 95 % stratified-bootstrap intervals (``rliable``) are printed. A checkpoint's J on its
run's evaluation scenarios is checked against the record (the same weights and statistics
give the same flight). Validation only: never the test set.

Written here because neither the RL Zoo nor SB3 re-chooses a run's model after training.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from agents.evaluate import episode_J
from agents.robustness import PolicyEntry, fly_all
from agents.scenarios import scenario_set
from agents.seeds import evaluated_run, flies_as_recorded, interval_estimates, seed_number


def seed_runs(study: Path) -> dict[int, Path]:
    """Each seed's run folder with evaluations (``seed_S/<algo>/<env>_1``) of a study, by seed."""
    folders = sorted(Path(study).glob("seed_*"), key=seed_number)
    return {seed_number(f): run for f in folders if (run := evaluated_run(f)) is not None}


def checkpoint(runs: list[Path], steps: int) -> Path:
    """The checkpoint at ``steps`` in the first of ``runs`` that holds it; ``SystemExit`` if none does."""
    for run in runs:
        path = run / f"rl_model_{steps}_steps.zip"
        if path.is_file():
            return path
    raise SystemExit(f"no rl_model_{steps}_steps.zip in {', '.join(map(str, runs))}")


def summary(name: str, rows: np.ndarray) -> str:
    """A choice's mean and IQM over seeds with intervals, and each seed's mean J."""
    est = interval_estimates(rows)
    return (f"{name}: mean J {est['mean']['value']:.4g} ({est['mean']['low']:.4g}-{est['mean']['high']:.4g}), "
            f"IQM {est['iqm']['value']:.4g} ({est['iqm']['low']:.4g}-{est['iqm']['high']:.4g}); seeds "
            + ", ".join(f"{m:.4g}" for m in rows.mean(axis=1)))


def iqm(values: list[float]) -> float:
    """The interquartile mean (rliable's) of one candidate's J over scenarios."""
    from rliable import metrics

    return float(metrics.aggregate_iqm(np.asarray(values, dtype=float)))


STATISTICS = {"mean": lambda values: float(np.mean(values)), "iqm": iqm}
"""What a candidate is chosen by: the lowest of these over its J on the scenarios it is chosen on."""


def main(argv: list[str] | None = None) -> int:
    """Fly, choose and print (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("studies", type=Path, nargs="+",
                        help="agents.seeds folders with every checkpoint (logs/seeds/NAME); the first's records")
    parser.add_argument("--every", type=int, required=True, help="every K-th evaluation is a candidate")
    parser.add_argument("--from", dest="start", type=int, default=0, help="candidates from this many steps on")
    parser.add_argument("--choose-on", type=int, default=50, help="the first N validation scenarios (default 50)")
    parser.add_argument("--skip", type=int, default=50, help="judged on validation scenarios past this (default 50)")
    parser.add_argument("--by", choices=sorted(STATISTICS), default="mean",
                        help="choose the lowest mean (default) or IQM of J over the scenarios")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--json", type=Path, default=None, help="save the candidates' and choices' J here")
    args = parser.parse_args(argv)
    if args.every < 1 or args.choose_on < 1 or args.skip < args.choose_on:
        raise SystemExit("--every and --choose-on must be at least 1, and --skip at least --choose-on")
    folders = [seed_runs(s) for s in args.studies]
    records = {seed: json.loads((run / "evaluations.json").read_text()) for seed, run in sorted(folders[0].items())}
    for seed, record in records.items():
        if args.choose_on < len(record["scenarios"]):
            raise SystemExit(f"--choose-on {args.choose_on}: seed {seed}'s run evaluated on the first "
                             f"{len(record['scenarios'])}; choose on at least those")
    candidates = {seed: [e for e in record["evaluations"][args.every - 1::args.every] if e["timesteps"] >= args.start]
                  for seed, record in records.items()}
    choose_on = scenario_set("validation", first=args.choose_on)
    entries = [PolicyEntry(f"seed_{seed}@{e['timesteps']}",
                           str(checkpoint([f[seed] for f in folders if seed in f], e["timesteps"])))
               for seed, evaluations in candidates.items() for e in evaluations]
    flown = dict(zip((e.label for e in entries), fly_all(entries, choose_on, jobs=args.jobs), strict=True))
    J = {label: [episode_J(x) for x in flights] for label, flights in flown.items()}
    chosen: dict[str, dict[int, int]] = {"first_20_record": {}, f"first_{args.choose_on}": {}}
    statistic = STATISTICS[args.by]
    for seed, evaluations in candidates.items():
        for e in evaluations:
            label = f"seed_{seed}@{e['timesteps']}"
            if not flies_as_recorded(J[label], e["objective_J"]):
                raise SystemExit(f"{label}: its checkpoint flies J {J[label][:3]}..., "
                                 f"its record {e['objective_J'][:3]}...")
        chosen["first_20_record"][seed] = min(evaluations, key=lambda e: statistic(e["objective_J"]))["timesteps"]
        chosen[f"first_{args.choose_on}"][seed] = min(
            evaluations, key=lambda e: statistic(J[f"seed_{seed}@{e['timesteps']}"]))["timesteps"]
    judge = scenario_set("validation")[args.skip:]
    kept = [PolicyEntry(f"seed_{seed}@kept", str(run / "best_model.zip")) for seed, run in sorted(folders[0].items())]
    picks = sorted({f"seed_{s}@{t}" for choice in chosen.values() for s, t in choice.items()})
    held = [PolicyEntry(label, next(e.spec for e in entries if e.label == label)) for label in picks] + kept
    judged = {e.label: [episode_J(x) for x in f] for e, f in zip(held, fly_all(held, judge, jobs=args.jobs),
                                                                   strict=True)}
    print(f"{sum(map(len, candidates.values()))} candidates flown on validation 1-{args.choose_on}; "
          f"judged on {args.skip + 1}-{args.skip + len(judge)}; chosen by {args.by}")
    rows = {"kept by the run": np.array([judged[e.label] for e in kept])}
    for name, choice in chosen.items():
        print(f"chosen on {name}: " + ", ".join(f"seed {s} at {t}" for s, t in choice.items()))
        rows[name] = np.array([judged[f"seed_{s}@{t}"] for s, t in choice.items()])
    for name, matrix in rows.items():
        print(summary(name, matrix))
    if args.json:
        record = {"choose_on": args.choose_on, "skip": args.skip, "by": args.by, "chosen": chosen,
                  "candidates_J": J, "judged_J": judged}
        args.json.write_text(json.dumps(record, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
