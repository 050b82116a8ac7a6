"""What moves a run's J between checkpoints: the network's weights or its observation statistics.

``python scripts/statistics_swap.py RUN --steps 940000 1000000 [--first 20] [--jobs 2] [--json FILE]``

A policy trained with ``VecNormalize`` reads its observations through running statistics
(mean and variance) that go on changing as long as training does, even when the learning rate
has fallen to zero. When a run's J jumps between two checkpoints, this tells the two causes
apart: every pair of one checkpoint's weights (``rl_model_<A>_steps.zip``) and another's
statistics (``rl_model_vecnormalize_<B>_steps.pkl``) of the run folder ``RUN`` flies the first
``--first`` validation scenarios, and the mean, median and worst J of each pair are printed,
weights by row and statistics by column. A pair of one checkpoint's own files is checked
against the run's record (the same weights and statistics give the same flight). Validation
only: never the test set.

Written here because neither SB3 nor the RL Zoo flies a model with another checkpoint's
statistics; a pair is a folder of links that :func:`agents.trained.load_trained` reads as
any checkpoint.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from agents.evaluate import episode_J
from agents.robustness import PolicyEntry, fly_all
from agents.scenarios import scenario_set
from agents.seeds import flies_as_recorded


def paired_checkpoint(run: Path, weights: int, statistics: int, folder: Path) -> Path:
    """A checkpoint in ``folder`` with ``run``'s weights at ``weights`` steps and its statistics at ``statistics``."""
    model = run / f"rl_model_{weights}_steps.zip"
    stats = run / f"rl_model_vecnormalize_{statistics}_steps.pkl"
    zoo = [p.parent for p in run.glob("*/args.yml")]
    for path in (model, stats):
        if not path.is_file():
            raise SystemExit(f"no {path.name} in {run}")
    if len(zoo) != 1:
        raise SystemExit(f"{run} is not a run folder of train.py (no <env>/args.yml)")
    folder.mkdir(parents=True)
    (folder / zoo[0].name).symlink_to(zoo[0].resolve())
    (folder / model.name).symlink_to(model.resolve())
    (folder / f"rl_model_vecnormalize_{weights}_steps.pkl").symlink_to(stats.resolve())
    return folder / model.name


def main(argv: list[str] | None = None) -> int:
    """Fly every pair and print the tables (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run folder of train.py with its checkpoints (seed_S/ppo/<env>_1)")
    parser.add_argument("--steps", type=int, nargs="+", required=True, help="the checkpoints, by their steps")
    parser.add_argument("--first", type=int, default=20, help="the first N validation scenarios (default 20)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--json", type=Path, default=None, help="save every pair's J here")
    args = parser.parse_args(argv)
    if len(set(args.steps)) < 2 or args.first < 1:
        raise SystemExit("--steps needs at least two different checkpoints, and --first at least 1")
    record = json.loads((args.run / "evaluations.json").read_text())
    recorded = {e["timesteps"]: e["objective_J"] for e in record["evaluations"]}
    pairs = [(a, b) for a in args.steps for b in args.steps]
    with tempfile.TemporaryDirectory() as tmp:
        entries = [PolicyEntry(f"{a}/{b}", str(paired_checkpoint(args.run, a, b, Path(tmp) / f"{a}_{b}")))
                   for a, b in pairs]
        flown = fly_all(entries, scenario_set("validation", first=args.first), jobs=args.jobs)
    J = {e.label: [episode_J(x) for x in f] for e, f in zip(entries, flown, strict=True)}
    for a in args.steps:
        if a in recorded and not flies_as_recorded(J[f"{a}/{a}"], recorded[a]):
            raise SystemExit(f"checkpoint {a} flies J {J[f'{a}/{a}'][:3]}..., its record {recorded[a][:3]}...")
    for name, stat in (("mean", np.mean), ("median", np.median), ("worst", np.max)):
        print(f"\n{name} J on validation 1-{args.first}: weights (rows) with statistics (columns)")
        print("| weights \\ statistics | " + " | ".join(map(str, args.steps)) + " |")
        print("| --- |" + " --- |" * len(args.steps))
        for a in args.steps:
            print(f"| {a} | " + " | ".join(f"{stat(J[f'{a}/{b}']):.4g}" for b in args.steps) + " |")
    if args.json:
        args.json.write_text(json.dumps({"run": str(args.run), "first": args.first, "J": J}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
