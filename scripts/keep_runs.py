"""Copy a seeds study's kept models into the repository, small enough to commit.

``python scripts/keep_runs.py logs/seeds/NAME runs/NAME``

A study folder of :mod:`agents.seeds` holds every checkpoint of every seed (megabytes a
run). What the report (:mod:`agents.report`) and a later session need is much less, and
this copies only that, in the same layout, so the copy is itself a study folder:

- each run's kept model (``best_model.zip``, ``best_model.vecnormalize.pkl``), its
  evaluations (``evaluations.json``, and the Zoo's ``evaluations.npz``, from which a resumed
  run knows its best so far) and its configuration and record (``<env>/args.yml``,
  ``config.yml``, ``command.txt``, ``provenance.json``): ``python -m agents.report
  --controllers LABEL=runs/NAME`` flies it,
  and ``python -m agents.seeds ... --out runs --name NAME --aggregate-only`` aggregates it;
- its last checkpoint and that checkpoint's statistics: they say how far it trained, and
  ``python -m agents.seeds`` with the study's command and ``--out`` the copy's parent
  goes on from them for a run short of its steps (:func:`agents.seeds.train_seed`). In
  another clone, copy it back first (``cp -r runs/NAME logs/seeds/``), so the new
  checkpoints stay out of the repository, and keep again when done;
- the study's ``seeds.json``, if it was aggregated.

Nothing is edited; a file already in ``DEST`` is replaced. Written here because the RL Zoo
keeps whole run folders and has no notion of which files a report needs.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

KEPT = ("best_model.zip", "best_model.vecnormalize.pkl", "evaluations.json", "evaluations.npz")
"""The files of a run folder that are kept, beside its env folder's :data:`CONFIGURATION`."""
CONFIGURATION = ("args.yml", "config.yml", "command.txt", "provenance.json")


def kept_files(study: Path) -> list[Path]:
    """The files of ``study`` to keep, relative to it (module docstring)."""
    from agents.seeds import run_progress
    from agents.train import checkpoint_sibling

    files = [Path("seeds.json")] if (study / "seeds.json").is_file() else []
    for config in sorted(study.glob("seed_*/*/*/*/config.yml")):
        run = config.parent.parent
        files += [(run / name).relative_to(study) for name in KEPT if (run / name).is_file()]
        files += [(config.parent / n).relative_to(study) for n in CONFIGURATION if (config.parent / n).is_file()]
        checkpoint = run_progress(run)[2]
        if checkpoint is not None:
            statistics = checkpoint_sibling(checkpoint, "vecnormalize")
            files += [p.relative_to(study) for p in (checkpoint, statistics) if p.is_file()]
    return files


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments and copy :func:`kept_files`."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path, help="a study folder of python -m agents.seeds")
    parser.add_argument("dest", type=Path, help="where to copy its kept files")
    args = parser.parse_args(argv)
    files = kept_files(args.study)
    if not files:
        raise SystemExit(f"{args.study}: no seed runs (seed_*/<algo>/<env>_1/<env>/config.yml) in it")
    for relative in files:
        (args.dest / relative).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(args.study / relative, args.dest / relative)
    size = sum((args.dest / f).stat().st_size for f in files)
    print(f"{len(files)} files, {size / 1e6:.1f} MB, in {args.dest}")


if __name__ == "__main__":
    main()
