"""Several seeds of one training configuration, trained and aggregated by one command.

``python -m agents.seeds --seeds 0 1 2 3 4 [--name NAME] [--out DIR] [--jobs J] [--threads T] [--ray ADDRESS]
[--aggregate-only] TRAIN_FLAGS...``

Every flag this command does not know goes to ``python train.py`` (``--algo ppo -n 300000
--hyperparams ...``). Seed ``S`` trains with ``--seed S -f DIR/NAME/seed_S`` (its run
folder ``DIR/NAME/seed_S/<algo>/<env>_1``), the seeds spread over a local pool of ``--jobs``
processes or a Ray cluster (:mod:`agents.pool`; on a cluster the run folders are written
on the nodes, so ``DIR`` should be a shared file system). Locally each run gets an equal
share of the cores' threads (the physics' and torch's; ``--threads`` sets it). A seed whose run reached its
steps is not trained again, and one that was stopped goes on from its last checkpoint
(``--save-freq`` sets how often they are written), so a stopped study picks up where it was.

Then the runs are aggregated (``--aggregate-only`` does only that): each seed's kept
model is its evaluation with the lowest mean J on the evaluation scenarios (the first
``--eval-episodes`` of the validation set, the Zoo's ``best_model.zip``), and its J on each
of them is a row of a seeds-by-scenarios score matrix. ``DIR/NAME/seeds.json`` and the
printed table give, over the seeds, the mean and the interquartile mean (IQM) of J with
95 % stratified-bootstrap intervals (``rliable``), the median and worst seed's mean J, each
seed's figure, and the fixed laws' mean and IQM of J on the same scenarios. These are validation
figures, for choosing among configurations; the sealed test set is flown only for final
figures (:mod:`agents.evaluate`).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tether_env.provenance import command_line

from .pool import check_jobs, run_tasks

ROOT = Path(__file__).resolve().parent.parent
BOOTSTRAP_REPS = 2000
"""Bootstrap resamples of the intervals."""


def run_progress(run: Path) -> tuple[int, int, Path | None]:
    """A run folder's steps to train (:func:`agents.train.run_steps`), steps reached and last checkpoint (or None)."""
    from .train import checkpoint_steps, run_steps

    (config,) = run.glob("*/config.yml")
    target = run_steps(config.parent)
    checkpoints = sorted(run.glob("rl_model_*_steps.zip"), key=checkpoint_steps)
    if not checkpoints:
        return target, 0, None
    return target, checkpoint_steps(checkpoints[-1]), checkpoints[-1]


class SeedStopped(RuntimeError):
    """A seed's run was stopped (Ctrl-C or SIGTERM, status 130) after writing a checkpoint."""


def train_seed(train_flags: Sequence[str], seed: int, folder: str, threads: int = 0) -> str:
    """Train one seed (``python train.py FLAGS --seed S -f FOLDER``) to its steps; its run folder.

    A run that reached its steps is not trained again. A run stopped before them (Ctrl-C,
    SIGTERM, a machine that went away) goes on from its last checkpoint
    (``train.py --resume``, which keeps its evaluations); one stopped before its first
    checkpoint starts again; a run stopped now raises :class:`SeedStopped` (the command then
    exits with status 130). ``threads`` > 0 caps the compiled physics' and torch's threads
    of the run, so that seeds trained side by side do not oversubscribe the cores.
    """
    runs = sorted(p.parent.parent for p in Path(folder).glob("*/*/*/config.yml"))
    if len(runs) > 1:
        raise RuntimeError(f"seed {seed}: expected one run in {folder}, found {len(runs)}")
    cmd = [sys.executable, str(ROOT / "train.py"), *train_flags, "--seed", str(seed), "-f", folder]
    if runs:
        target, reached, checkpoint = run_progress(runs[0])
        if reached >= target:
            return str(runs[0])
        if checkpoint is None:
            shutil.rmtree(runs[0])
        else:
            cmd = [sys.executable, str(ROOT / "train.py"), "--resume", str(checkpoint), "-n", str(target)]
    env = dict(os.environ)
    if threads > 0:
        env["NUMBA_NUM_THREADS"] = str(threads)
        cmd += ["--num-threads", str(threads)]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=False, env=env)
    with (Path(folder) / "train.log").open("a") as log:
        log.write(out.stdout + out.stderr)
    if out.returncode == 130:
        raise SeedStopped(f"seed {seed} stopped with a checkpoint in {folder}; the same command goes on from it")
    if out.returncode != 0:
        raise RuntimeError(f"seed {seed} failed ({out.returncode}); see {folder}/train.log:\n{out.stderr[-2000:]}")
    run = evaluated_run(folder)
    if run is None:
        raise RuntimeError(f"seed {seed}: no run with evaluations in {folder}")
    return str(run)


def evaluated_run(folder: str | Path) -> Path | None:
    """The run folder under a seed's folder that has evaluations (None: none); ``RuntimeError`` if several."""
    runs = sorted(Path(folder).glob("*/*/evaluations.json"))
    if len(runs) > 1:
        raise RuntimeError(f"expected one run with evaluations in {folder}, found {len(runs)}")
    return runs[0].parent if runs else None


def seed_number(path: Path) -> int:
    """The ``S`` of the ``seed_S`` folder in a path (0 if none)."""
    match = re.search(r"seed_(-?\d+)", str(path))
    return int(match.group(1)) if match else 0


def kept_models(study: Path) -> list[tuple[str, Path]]:
    """``(seed_S, kept model)`` of each trained seed of a study folder, by seed; ``ValueError`` if none."""
    models = sorted(Path(study).glob("seed_*/*/*/best_model.zip"), key=seed_number)
    if not models:
        raise ValueError(f"no seed_*/<algo>/<env>_1/best_model.zip under {study}")
    return [(f"seed_{seed_number(m)}", m) for m in models]


def kept_evaluation(run: Path) -> dict[str, Any]:
    """The run's evaluation with the lowest mean J (its best model), with the run's scenarios and baselines."""
    record = json.loads((run / "evaluations.json").read_text())
    if not record["evaluations"]:
        raise ValueError(f"{run} has no evaluation")
    best = min(record["evaluations"], key=lambda e: e["objective_J_mean"])
    return {"timesteps": best["timesteps"], "objective_J": best["objective_J"], "scenarios": record["scenarios"],
            "baselines": {k: v["objective_J"] for k, v in record["baselines"].items()}}


def flies_as_recorded(flown: Sequence[float], recorded: Sequence[float]) -> bool:
    """Whether a checkpoint flown again gives its evaluation record's J on the scenarios both cover (to 1e-9).

    The same weights and statistics on the same scenarios give the same flight, so a mismatch
    means the checkpoint is not the model its record evaluated.
    """
    n = min(len(flown), len(recorded))
    return bool(np.allclose(np.asarray(flown[:n], dtype=float), np.asarray(recorded[:n], dtype=float),
                            rtol=1e-9, atol=0.0))


def bootstrap_intervals(scores: dict[str, np.ndarray], function: Callable[[np.ndarray], np.ndarray],
                        seed: int = 0) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """``rliable``'s point estimates and 95 % stratified-bootstrap intervals of ``function``, seeded.

    ``scores`` maps a name to a runs-by-tasks matrix. rliable's stratified bootstrap draws its
    resamples from NumPy's global generator and ignores its ``random_state`` argument, so the
    global generator is seeded here for the call and given back its state after it: the
    same scores give the same intervals.
    """
    from rliable import library

    state = np.random.get_state()  # noqa: NPY002  (rliable draws from the legacy global generator)
    np.random.seed(seed)  # noqa: NPY002
    try:
        return library.get_interval_estimates(scores, function, reps=BOOTSTRAP_REPS)
    finally:
        np.random.set_state(state)  # noqa: NPY002


def interval_estimates(scores: np.ndarray, seed: int = 0) -> dict[str, dict[str, float]]:
    """Mean and IQM of a runs-by-tasks score matrix with 95 % stratified-bootstrap intervals (``rliable``)."""
    from rliable import metrics

    def aggregates(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_mean(x), metrics.aggregate_iqm(x)])

    point, intervals = bootstrap_intervals({"J": scores}, aggregates, seed)
    return {name: {"value": float(point["J"][i]), "low": float(intervals["J"][0, i]),
                   "high": float(intervals["J"][1, i])} for i, name in enumerate(("mean", "iqm"))}


def aggregate(runs: Sequence[Path], seeds: Sequence[int]) -> dict[str, Any]:
    """The figures of ``seeds.json`` (module docstring) from each seed's run folder."""
    from rliable import metrics

    kept = [kept_evaluation(run) for run in runs]
    if any(k["scenarios"] != kept[0]["scenarios"] for k in kept):
        raise ValueError("the seeds were evaluated on different scenarios: they cannot be aggregated")
    scores = np.array([k["objective_J"] for k in kept], dtype=float)
    per_seed = scores.mean(axis=1)
    return {
        "seeds": list(seeds),
        "runs": [str(r) for r in runs],
        "n_scenarios": scores.shape[1],
        "per_seed": [{"seed": s, "kept_at": k["timesteps"], "objective_J_mean": float(m)}
                     for s, k, m in zip(seeds, kept, per_seed, strict=True)],
        "objective_J": interval_estimates(scores),
        "median_seed_J_mean": float(np.median(per_seed)),
        "worst_seed_J_mean": float(per_seed.max()),
        "baselines_J_mean": {k: float(np.mean(v)) for k, v in kept[0]["baselines"].items()},
        "baselines_J_iqm": {k: float(metrics.aggregate_iqm(np.array([v], dtype=float)))
                            for k, v in kept[0]["baselines"].items()},
    }


def markdown(summary: dict[str, Any]) -> str:
    """The summary as a table."""
    j = summary["objective_J"]
    lines = [f"{len(summary['seeds'])} seeds on {summary['n_scenarios']} validation scenarios (each seed's kept model)",
             "", "| mean J (95 % CI) | IQM J (95 % CI) | median seed | worst seed |", "| --- | --- | --- | --- |",
             f"| {j['mean']['value']:.4g} ({j['mean']['low']:.4g}-{j['mean']['high']:.4g}) | "
             f"{j['iqm']['value']:.4g} ({j['iqm']['low']:.4g}-{j['iqm']['high']:.4g}) | "
             f"{summary['median_seed_J_mean']:.4g} | {summary['worst_seed_J_mean']:.4g} |", ""]
    lines += [f"- seed {p['seed']}: mean J {p['objective_J_mean']:.4g}, kept at {p['kept_at']} steps"
              for p in summary["per_seed"]]
    lines += [f"- `{law}` on the same scenarios: mean J {value:.4g}, IQM {summary['baselines_J_iqm'][law]:.4g}"
              for law, value in summary["baselines_J_mean"].items()]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m agents.seeds", description=__doc__.splitlines()[0],
                                     epilog="Every other flag goes to python train.py.")
    parser.add_argument("--seeds", type=int, nargs="+", required=True, help="the seeds to train")
    parser.add_argument("--name", default="study", help="the study's folder name under --out (default study)")
    parser.add_argument("--out", type=Path, default=Path("logs/seeds"), help="parent folder (default logs/seeds)")
    parser.add_argument("--jobs", type=int, default=2, help="seeds trained at once (default 2)")
    parser.add_argument("--threads", type=int, default=None,
                        help="threads of each run (default: the cores shared among --jobs runs)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS", help="train the seeds on this Ray cluster")
    parser.add_argument("--aggregate-only", action="store_true", help="aggregate the runs already there")
    args, train_flags = parser.parse_known_args(argv)
    check_jobs(args.jobs)
    if len(set(args.seeds)) != len(args.seeds):
        raise SystemExit(f"--seeds must differ, got {args.seeds}")
    if {"--seed", "-f", "--log-folder", "--num-threads"} & set(train_flags):
        raise SystemExit("--seed, -f and --num-threads are this command's to set (--threads), one per seed")
    if args.threads is not None and args.threads < 1:
        raise SystemExit(f"--threads must be at least 1, got {args.threads}")
    study = args.out / args.name
    folders = [str((study / f"seed_{s}").resolve()) for s in args.seeds]
    for folder in folders:
        Path(folder).mkdir(parents=True, exist_ok=True)
    if args.aggregate_only:
        runs = [evaluated_run(f) for f in folders]
        if any(r is None for r in runs):
            raise SystemExit(f"--aggregate-only: no run yet for seeds "
                             f"{[s for s, r in zip(args.seeds, runs, strict=True) if r is None]}")
        paths = [r for r in runs if r is not None]
    else:
        threads = max(1, (os.cpu_count() or 1) // min(args.jobs, len(args.seeds))) if args.ray is None else 0
        threads = args.threads if args.threads is not None else threads
        tasks = [(train_flags, s, f, threads) for s, f in zip(args.seeds, folders, strict=True)]
        try:
            paths = [Path(p) for p in run_tasks(train_seed, tasks, jobs=args.jobs, address=args.ray)]
        except SeedStopped as stopped:
            print(stopped, file=sys.stderr)
            return 130
    summary = aggregate(paths, args.seeds)
    summary["command"] = command_line("agents.seeds", argv)
    (study / "seeds.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(markdown(summary), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
