"""Add ``ppo.yml``'s hand-tuned PPO hyperparameters to an Optuna study as one trial.

A study's next free trial then runs them, so its table shows where the hand-tuned entry
(the residual's, ``TetherReelResidualRandom-v1``) stands among the searched ones. The
names are those of :func:`agents.samplers.sample_ppo_params`; SB3's ``ent_coef = 0`` is
its range's floor, 1e-8. Optuna has the call (``Study.enqueue_trial``); this script only
names the values and opens the journal as the RL Zoo does (direction ``maximize``, the
return ``-J``)::

    python scripts/enqueue_trial.py logs/studies/force_5ms.log --study-name force_5ms
"""

from __future__ import annotations

import argparse

import optuna
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend

HAND_TUNED = {
    "batch_size_pow": 7, "n_steps_pow": 10, "one_minus_gamma": 0.001, "one_minus_gae_lambda": 0.05,
    "learning_rate": 3e-4, "ent_coef": 1e-8, "clip_range": 0.2, "n_epochs": 10, "max_grad_norm": 0.5,
    "net_arch": "small", "activation_fn": "tanh", "log_std_init": -1.5, "use_sde": False,
}
"""The residual's entry of ``agents/hyperparams/ppo.yml`` in the sampler's parameters."""


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments and enqueue :data:`HAND_TUNED`."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("journal", help="the study's journal file (created if absent)")
    parser.add_argument("--study-name", required=True)
    args = parser.parse_args(argv)
    storage = JournalStorage(JournalFileBackend(args.journal))
    study = optuna.create_study(study_name=args.study_name, storage=storage, direction="maximize",
                                load_if_exists=True)
    study.enqueue_trial(HAND_TUNED)
    print(f"enqueued the hand-tuned hyperparameters in {args.study_name} ({len(study.trials)} trials before)")


if __name__ == "__main__":
    main()
