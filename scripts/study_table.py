"""An Optuna study of ``train.py --optimize`` as a Markdown table: each trial's J and hyperparameters.

``python scripts/study_table.py JOURNAL --study-name NAME [--markdown PATH]`` reads a
study from its journal file (``--storage JOURNAL`` of the runs) and prints, for each trial,
its state, the mean J of each intermediate evaluation (minus the Zoo's reported value:
the mean J on the evaluation scenarios) and its final one, and the sampled
hyperparameters (``agents/samplers.py``), best trial first. Optuna's own ``optuna trials
--storage JOURNAL --storage-class JournalFileBackend --study-name NAME`` gives the same
trials unformatted.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import optuna

SHOWN = ("log_std_init", "use_sde", "sde_sample_freq", "learning_rate", "n_steps_pow", "batch_size_pow", "n_epochs",
         "one_minus_gamma", "one_minus_gae_lambda", "clip_range", "ent_coef", "net_arch", "activation_fn",
         "max_grad_norm")
"""Hyperparameters in the table, in this order."""


def _fmt(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.3g}"
    return "" if value is None else str(value)


def study_table(journal: Path, study_name: str) -> str:
    """The study's trials as Markdown (module docstring)."""
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(journal)))
    study = optuna.load_study(study_name=study_name, storage=storage)
    trials = sorted(study.trials, key=lambda t: (t.value is None, -(t.value or 0.0)))
    n_evals = max((len(t.intermediate_values) for t in trials), default=0)
    head = ["trial", "state", *[f"J eval {i + 1}" for i in range(n_evals)], "J final", *SHOWN]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for t in trials:
        evals = [-t.intermediate_values[k] for k in sorted(t.intermediate_values)]
        cells = [str(t.number), t.state.name.lower(), *[_fmt(v) for v in evals], *[""] * (n_evals - len(evals)),
                 _fmt(None if t.value is None else -t.value), *[_fmt(t.params.get(k)) for k in SHOWN]]
        lines.append("| " + " | ".join(cells) + " |")
    complete = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    lines += ["", f"{len(complete)} complete trials of {len(trials)}; "
              f"best: trial {study.best_trial.number}, mean J {-study.best_value:.4g}" if complete else ""]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Print (and write) the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("journal", type=Path, help="the study's journal file")
    parser.add_argument("--study-name", required=True)
    parser.add_argument("--markdown", type=Path, default=None, help="write the table here too")
    args = parser.parse_args(argv)
    text = study_table(args.journal, args.study_name)
    print(text, end="")
    if args.markdown is not None:
        args.markdown.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
