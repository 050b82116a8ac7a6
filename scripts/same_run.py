"""Say whether two training runs are the same run, bit for bit.

``python scripts/same_run.py RUN_A RUN_B``

``RUN_A`` and ``RUN_B`` are run folders of ``train.py`` (``logs/ppo/ENV_1``, or a kept copy
under ``runs/``). Every file the two folders share among those a run's result rests on is
compared exactly:

- each model zip (kept best, checkpoints, final): every tensor of the network and of the
  optimiser state, and the step count it was saved at;
- each normalisation statistics pickle: the observation and return running means,
  variances and counts;
- ``evaluations.npz`` (the Zoo's evaluation record) array by array, and
  ``evaluations.json``'s evaluations, their step counts and every scenario's J.

Wall-clock fields, file dates and paths are left out: they differ between two runs of the
same command. A file only one folder has is listed, not compared, so a kept copy (pruned
by ``scripts/keep_runs.py``) can be held against a whole run folder. It prints one line a
file and exits 1 if any compared file differs or nothing could be compared. Written here
because neither SB3 nor the RL Zoo compares two runs.
"""

from __future__ import annotations

import argparse
import json
import pickle
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np


def _same(a: Any, b: Any) -> bool:
    """Whether two nested structures of tensors, arrays and plain values are equal exactly."""
    import torch

    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return a.keys() == b.keys() and all(_same(a[key], b[key]) for key in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, torch.Tensor) and isinstance(b, torch.Tensor):
        return a.dtype == b.dtype and a.shape == b.shape and bool(torch.equal(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    return bool(a == b)


def same_model(a: Path, b: Path) -> bool:
    """Two SB3 model zips hold the same network, optimiser state and step count."""
    from stable_baselines3.common.save_util import load_from_zip_file

    data_a, params_a, _ = load_from_zip_file(a, device="cpu")
    data_b, params_b, _ = load_from_zip_file(b, device="cpu")
    return data_a["num_timesteps"] == data_b["num_timesteps"] and _same(params_a, params_b)


def same_statistics(a: Path, b: Path) -> bool:
    """Two VecNormalize pickles hold the same running statistics."""

    def statistics(path: Path) -> list[Any]:
        with path.open("rb") as file:
            normalize = pickle.load(file)
        rms = [normalize.obs_rms, normalize.ret_rms]
        return [[r.mean, r.var, r.count] for r in rms]

    return _same(statistics(a), statistics(b))


def same_evaluations_npz(a: Path, b: Path) -> bool:
    """Two Zoo evaluation records hold the same arrays."""
    with np.load(a) as left, np.load(b) as right:
        return sorted(left.files) == sorted(right.files) and all(
            np.array_equal(left[key], right[key]) for key in left.files)


def same_evaluations_json(a: Path, b: Path) -> bool:
    """Two ``evaluations.json`` hold the same evaluations: step counts and each scenario's J."""
    def record(path: Path) -> list[tuple[int, list[float]]]:
        evaluations = json.loads(path.read_text())["evaluations"]
        return [(e["timesteps"], e["objective_J"]) for e in evaluations]

    return record(a) == record(b)


def comparison(name: str):
    """The comparison for a file of a run folder, or None if a run's result does not rest on it."""
    if name.endswith(".zip"):
        return same_model
    if name.endswith(".pkl") and "vecnormalize" in name:
        return same_statistics
    return {"evaluations.npz": same_evaluations_npz, "evaluations.json": same_evaluations_json}.get(name)


def compare(run_a: Path, run_b: Path) -> dict[str, str]:
    """Each result file of either run (relative path) against ``same``, ``differs`` or ``only in A``/``B``."""
    for run in (run_a, run_b):
        if not run.is_dir():
            raise ValueError(f"run folder {run} is not a folder")
    files = {}
    for side, run in (("A", run_a), ("B", run_b)):
        for path in run.rglob("*"):
            if path.is_file() and comparison(path.name) is not None:
                files.setdefault(path.relative_to(run).as_posix(), set()).add(side)
    verdicts = {}
    for name in sorted(files):
        if files[name] != {"A", "B"}:
            verdicts[name] = f"only in {''.join(files[name])}"
            continue
        same = comparison(Path(name).name)(run_a / name, run_b / name)
        verdicts[name] = "same" if same else "differs"
    return verdicts


def main(argv: list[str] | None = None) -> int:
    """Print each file's verdict; 0 if every compared file is the same and one was compared."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("run_a", type=Path)
    parser.add_argument("run_b", type=Path)
    args = parser.parse_args(argv)
    verdicts = compare(args.run_a, args.run_b)
    for name, verdict in verdicts.items():
        print(f"{verdict:>10}  {name}")
    compared = [v for v in verdicts.values() if v in ("same", "differs")]
    print(f"{compared.count('same')} of {len(compared)} compared files the same")
    return 0 if compared and all(v == "same" for v in compared) else 1


if __name__ == "__main__":
    sys.exit(main())
