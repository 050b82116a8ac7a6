"""Ship the best seed of a seeds study as ``models/NAME.zip``, chosen on the validation set.

``python scripts/ship_model.py runs/NAME models/NAME [--scenarios validation] [--first K] [--max-action-change D]
[--jobs 2]``

Each seed's kept model (``seed_S/<algo>/<env>_1/best_model.zip``, its run's lowest mean J
on the first 20 validation scenarios) flies the whole ``--scenarios`` set (the 200
validation scenarios by default: never the test set), and the seed with the lowest mean J
ships (the lower seed on a tie); with ``--max-action-change D`` each flies, and is chosen,
with that slew limit (``slew:D:MODEL``, :mod:`agents.slew`), and ships to be flown so. Every
seed must have trained to its steps. The shipped
files, which :mod:`agents.trained` and ``python -m agents.evaluate --policy
models/NAME.zip`` read:

- ``NAME.zip`` and ``NAME.vecnormalize.pkl``: the kept model and the statistics it was
  evaluated with, copied, not edited;
- ``NAME.evaluations.json``: its run's evaluations during training;
- ``NAME.config.json``: the algorithm, env and env arguments (those it trained with and
  those its evaluations flew), the seed, its hyperparameters, its run's command and git
  revision (``<env>/provenance.json``, which it must have) and each resume's checkpoint,
  command and revision (``resumes``, empty for a run trained in one go), the study's command,
  the choice (each seed's mean J on the scenarios it was chosen on) and, with a slew
  limit, ``max_action_change`` and the specification to fly it by (``fly_as``).

Written here because the RL Zoo ships one run (``push_to_hub``), not the best of several
chosen on held-out scenarios.
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import sys
from pathlib import Path
from typing import Any

from agents.train import REPOSITORY


def seed_runs(study: Path) -> dict[int, Path]:
    """Each seed's run folder in a study of :mod:`agents.seeds`, by seed; SystemExit if one is unfinished."""
    from agents.seeds import evaluated_run, run_progress, seed_number

    runs = {}
    for folder in sorted(study.glob("seed_*"), key=seed_number):
        run = evaluated_run(folder)
        if run is None:
            continue
        target, reached, _ = run_progress(run)
        if reached < target:
            raise SystemExit(f"{run}: trained {reached} of its {target} steps; finish it before shipping")
        runs[seed_number(folder)] = run
    if not runs:
        raise SystemExit(f"{study}: no seed with a kept model (seed_*/<algo>/<env>_1/best_model.zip)")
    return runs


def mean_J(model: str, scenarios: str, first: int | None) -> float:
    """The model's mean J on the scenario set (:func:`agents.evaluate.evaluate`)."""
    from agents.evaluate import evaluate

    return float(evaluate(model, scenarios, first=first)["summary"]["objective_J"]["mean"])


def portable_command(command: str, root: Path = REPOSITORY) -> str:
    """A run's ``command.txt`` as typed in the repository: ``python train.py ARGS``, paths inside it relative.

    ``python -m agents.seeds`` starts each run with this interpreter's full path and the
    script's; the arguments are left as they were, quoted as :func:`shlex.join` quotes them.
    """
    words = shlex.split(command)
    if len(words) > 1 and Path(words[1]).name == "train.py":
        words = ["python", "train.py", *words[2:]]
    prefix = f"{root}/"
    return shlex.join(w[len(prefix):] if w.startswith(prefix) else w for w in words)


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments, choose the seed and write the files (module docstring)."""
    from agents.pool import run_tasks
    from agents.seeds import kept_evaluation
    from agents.train import PROVENANCE
    from agents.trained import zoo_run_config

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path, help="a study folder of python -m agents.seeds")
    parser.add_argument("dest", type=Path, help="the shipped model's path without .zip (models/NAME)")
    parser.add_argument("--scenarios", default="validation", help="the set the seed is chosen on (default validation)")
    parser.add_argument("--first", type=int, default=None, help="only its first K scenarios")
    parser.add_argument("--max-action-change", type=float, default=None,
                        help="fly and choose each seed with this slew limit, and ship it to be flown so")
    parser.add_argument("--jobs", type=int, default=2, help="seeds flown at once (default 2)")
    args = parser.parse_args(argv)
    from agents.slew import slew_prefix

    try:
        prefix = "" if args.max_action_change is None else slew_prefix(args.max_action_change)
    except ValueError as err:
        parser.error(str(err))
    if args.scenarios == "test":
        raise SystemExit("--scenarios test: the sealed test set is for the final figures, never for a choice")
    runs = seed_runs(args.study)
    models = {seed: run / "best_model.zip" for seed, run in runs.items()}
    means = dict(zip(models, run_tasks(mean_J, [(f"{prefix}{m}", args.scenarios, args.first) for m in models.values()],
                                       jobs=args.jobs), strict=True))
    best = min(means, key=lambda s: (means[s], s))
    for seed, value in means.items():
        print(f"seed {seed}: mean J {value:.4g} on {args.scenarios}{'' if args.first is None else f'[:{args.first}]'}"
              f"{'  <- ships' if seed == best else ''}")
    zoo = zoo_run_config(models[best])
    if zoo is None or zoo[1] is None:
        raise SystemExit(f"{models[best]}: no RL Zoo configuration (<env>/args.yml) beside it")
    provenance = zoo[1] / PROVENANCE
    if not provenance.is_file():
        raise SystemExit(f"{provenance} missing: the run does not say which code trained it")
    config: dict[str, Any] = dict(zoo[0])
    record = json.loads(provenance.read_text())
    config.update({key: record.get(key) for key in ("git_revision", "trained_agent", "resumed_from")})
    config["command"] = portable_command(record["command"])
    config["resumes"] = [{**resume, "command": portable_command(resume["command"])}
                         for resume in record.get("resumes", [])]
    import yaml

    config["hyperparams"] = dict(yaml.unsafe_load((zoo[1] / "config.yml").read_text()))
    summary = args.study / "seeds.json"
    if summary.is_file():
        config["study_command"] = json.loads(summary.read_text()).get("command")
    config["kept_at"] = kept_evaluation(runs[best])["timesteps"]
    config["chosen_on"] = {"scenarios": args.scenarios, "first": args.first,
                           "objective_J_mean": {str(s): v for s, v in means.items()}}
    dest = args.dest.with_suffix("") if args.dest.suffix == ".zip" else args.dest
    if args.max_action_change is not None:
        config["max_action_change"] = args.max_action_change
        config["fly_as"] = f"{prefix}{dest.with_name(dest.name + '.zip')}"
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(models[best], dest.with_name(dest.name + ".zip"))
    shutil.copy2(runs[best] / "best_model.vecnormalize.pkl", dest.with_name(dest.name + ".vecnormalize.pkl"))
    shutil.copy2(runs[best] / "evaluations.json", dest.with_name(dest.name + ".evaluations.json"))
    dest.with_name(dest.name + ".config.json").write_text(json.dumps(config, indent=1, default=str) + "\n")
    print(f"seed {best} shipped as {dest}.zip", file=sys.stderr)


if __name__ == "__main__":
    main()
