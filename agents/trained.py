"""Loading a trained Stable-Baselines3 model as a policy, with its normalisation statistics.

A model ``DIR/NAME.zip`` is either in a run folder of ``python train.py`` (the RL Zoo's
layout: ``DIR/<env>/args.yml`` and ``config.yml`` say the algorithm, the env and its
arguments; ``DIR/best_model.vecnormalize.pkl`` for ``best_model.zip``,
``DIR/<env>/vecnormalize.pkl`` for the final model or, for a checkpoint
``rl_model_<steps>_steps.zip``, ``rl_model_vecnormalize_<steps>_steps.pkl`` hold the
normalisation statistics), or shipped (``models/``) with, next to it:

- ``NAME.config.json`` (or ``config.json`` in ``DIR`` or its parent, the run folder of a
  checkpoint): the training configuration, whose ``"algo"`` names the algorithm,
  ``"env_kwargs"`` the env arguments it was trained with and ``"eval_env_kwargs"``, if
  any, those its evaluations flew instead (a finer bead count than training's);
  ``"training_max_action_change"``, if any, the slew limit it trained under
  (:class:`agents.slew_env.SlewLimitVecEnv`), which every flight of it keeps;
- ``NAME.vecnormalize.pkl`` (``rl_model_vecnormalize_<steps>_steps.pkl`` for a checkpoint,
  or ``vecnormalize.pkl`` in ``DIR``): SB3 ``VecNormalize`` statistics; observations are
  normalised with them before ``predict``.
"""

from __future__ import annotations

import json
import pickle
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .slew import training_slew_limit

ALGORITHMS = ("ppo", "sac", "td3", "a2c", "tqc", "ppo_lstm")
"""Algorithms with hyperparameters here, by the RL Zoo's names (``ppo_lstm``: sb3-contrib's RecurrentPPO)."""
ALIASES = {"recurrentppo": "ppo_lstm"}
"""Older names of :data:`ALGORITHMS` in saved configurations."""


def algorithm_class(algo: str) -> Any:
    """The SB3 (or sb3-contrib) class of an algorithm name."""
    algo = ALIASES.get(algo.lower(), algo.lower())
    if algo in ("ppo", "sac", "td3", "a2c"):
        import stable_baselines3 as sb3

        return getattr(sb3, algo.upper())
    if algo in ("tqc", "ppo_lstm"):
        import sb3_contrib

        return {"tqc": sb3_contrib.TQC, "ppo_lstm": sb3_contrib.RecurrentPPO}[algo]
    raise ValueError(f"algo must be one of {list(ALGORITHMS)}, got {algo!r}")


def zoo_run_config(path: Path) -> tuple[dict[str, Any], Path] | None:
    """A model in a run folder of the RL Zoo: its configuration and its ``<env>`` folder, or None."""
    import yaml

    saved = [p.parent for p in path.parent.glob("*/args.yml")]
    if len(saved) != 1:
        return None
    args = yaml.unsafe_load((saved[0] / "args.yml").read_text())  # the Zoo writes OrderedDicts
    hyperparams = yaml.unsafe_load((saved[0] / "config.yml").read_text()) or {}
    env_kwargs = hyperparams.get("env_kwargs") or args.get("env_kwargs") or {}
    config = {"algo": args["algo"], "env": args["env"], "env_kwargs": dict(env_kwargs), "seed": args.get("seed")}
    if (limit := training_slew_limit(hyperparams)) is not None:  # trained under a slew limit: fly with it
        config["training_max_action_change"] = limit
    if args.get("eval_env_kwargs"):  # the run's evaluations flew these (the Zoo's --eval-env-kwargs)
        config["eval_env_kwargs"] = dict(args["eval_env_kwargs"])
    return config, saved[0]


def _sibling(path: Path, suffix: str, fallback: str, folder: Path | None = None) -> Path | None:
    candidates = [path.with_name(path.stem + suffix), path.with_name(fallback), path.parent.parent / fallback]
    if folder is not None:
        candidates.insert(1, folder / fallback)
    if path.stem.startswith("rl_model_") and suffix == ".vecnormalize.pkl":  # SB3's checkpoint naming
        candidates.insert(0, path.with_name(path.stem.replace("rl_model_", "rl_model_vecnormalize_") + ".pkl"))
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    return None


class TrainedPolicy:
    """A trained model with SB3's ``predict``, its observations normalised as in training.

    ``normalization`` is the run's SB3 ``VecNormalize`` (loaded from its ``.pkl``, without an
    env); its own ``normalize_obs`` scales each observation. None: observations as they are.
    """

    def __init__(self, model: Any, normalization: Any = None, name: str = "trained") -> None:
        self.model = model
        self.normalization = normalization if getattr(normalization, "norm_obs", False) else None
        self.name = name

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        """The observation as the network saw it in training."""
        if self.normalization is None:
            return observation
        return np.asarray(self.normalization.normalize_obs(observation), dtype=np.float32)

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """SB3's ``predict`` on the normalised observation."""
        action, state = self.model.predict(
            self.normalize(np.asarray(observation, dtype=np.float32)),
            state=state,
            episode_start=episode_start,
            deterministic=deterministic,
        )
        return action, state


@dataclass(frozen=True)
class ModelFiles:
    """Where a trained model's parts lie (the module docstring's layouts): what :func:`load_trained` reads.

    ``config`` is the training configuration read from ``config_files`` (the Zoo run's
    ``args.yml`` and ``config.yml``, or ``NAME.config.json``; empty, and no files, if
    there is none); ``statistics`` the ``VecNormalize`` file, if any; ``zoo_folder`` the
    Zoo run's ``<env>`` folder, if the model is in one.
    """

    model: Path
    config: dict[str, Any]
    config_files: tuple[Path, ...]
    statistics: Path | None
    zoo_folder: Path | None

    def paths(self) -> tuple[Path, ...]:
        """Every file a flight of the model depends on, the model first."""
        return (self.model, *self.config_files, *(() if self.statistics is None else (self.statistics,)))


def model_files(path: str | Path) -> ModelFiles:
    """The files of the trained model at ``path`` (a ``.zip``)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no trained model at {path}")
    zoo = zoo_run_config(path)
    if zoo is not None:
        config, folder = zoo
        config_files: tuple[Path, ...] = (folder / "args.yml", folder / "config.yml")
    elif (config_path := _sibling(path, ".config.json", "config.json")) is not None:
        config, folder, config_files = json.loads(config_path.read_text()), None, (config_path,)
    else:
        config, folder, config_files = {}, None, ()
    statistics = _sibling(path, ".vecnormalize.pkl", "vecnormalize.pkl", folder)
    return ModelFiles(path, config, config_files, statistics, folder)


def load_trained(path: str | Path, device: str = "cpu") -> tuple[TrainedPolicy, dict[str, Any]]:
    """A trained model as a policy, and its training configuration (``"env"``, ``"env_kwargs"``, ...; empty if none).

    The algorithm comes from the saved configuration; without one, each algorithm is tried.
    It reads the files of :func:`model_files` and no others.
    """
    files = model_files(path)
    path, config, stats_path = files.model, files.config, files.statistics
    names = [config["algo"]] if "algo" in config else list(ALGORITHMS)
    model = None
    errors = []
    for algo in names:
        try:
            model = algorithm_class(algo).load(str(path), device=device)
            break
        except Exception as err:
            errors.append(f"{algo}: {err}")
    if model is None:
        raise ValueError(f"could not load {path} with any of {names}: {'; '.join(errors)}")
    normalization = None
    if files.zoo_folder is not None and path.name == "best_model.zip" and stats_path is not None \
            and stats_path.name != "best_model.vecnormalize.pkl":
        warnings.warn(f"{path} has no best_model.vecnormalize.pkl beside it (a run from before it was kept, or "
                      f"the Zoo's own): flown with {stats_path}, the final statistics, not its evaluation's",
                      stacklevel=2)
    if stats_path is not None:
        with stats_path.open("rb") as f:
            normalization = pickle.load(f)  # SB3's VecNormalize, pickled without its env
    return TrainedPolicy(model, normalization, name=str(path)), config
