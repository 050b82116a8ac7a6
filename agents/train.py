"""Train through the RL Zoo: ``python train.py --algo ppo`` is ``python -m rl_zoo3.train`` with this package's defaults.

Every flag of the Zoo's train script works (``python train.py --help`` lists them all):
hyperparameter files, ``--hyperparams`` overrides, schedules (``lin_3e-4``),
normalisation, ``--save-freq`` checkpoints, ``--eval-freq``, ``-i`` (train a trained
agent on), ``--optimize`` with ``--n-trials``, ``--storage`` and ``--study-name``, ``-tb``,
``--track``. Its other scripts read the run folders it writes (``python -m rl_zoo3.enjoy
--algo ppo --env ID --gym-packages tether_env -f logs``, ``record_video``, ``plots``,
``push_to_hub``). The defaults that differ from the Zoo's are :data:`DEFAULTS`: this
package's env, its hyperparameter files (``agents/hyperparams/<algo>.yml``), seed 0 and
the CPU.

What the package adds, in :class:`TetherExperimentManager` (the Zoo has none of it):

- the training envs step their physics as one batch (:class:`tether_env.sb3.TetherReelVecEnv`,
  each sub-env's results those of a single env) unless ``--vec-env subproc`` is asked for;
- every evaluation flies the same pinned scenarios, the first ``--eval-episodes`` of the
  validation set (:mod:`agents.scenarios`), and its return is ``-J``
  (:class:`tether_env.wrappers.ObjectiveReturn`): the Zoo's ``best_model.zip`` is the one
  with the lowest mean J on them, and an ``--optimize`` study's objective is minus that
  mean J;
- ``best_model.vecnormalize.pkl``: the normalisation statistics ``best_model.zip`` was
  evaluated with (:mod:`agents.trained` loads them with it);
- ``evaluations.json``: each evaluation's J per scenario, beside the fixed laws'
  (:data:`BASELINES`, flown once as passive laws) and the win rate against each
  (:class:`agents.callbacks.ObjectiveRecord`), and J of the training episodes in TensorBoard;
- checkpoints (``rl_model_<steps>_steps.zip``) carry the normalisation statistics and the
  replay buffer, are written whole even when Ctrl-C or SIGTERM lands during the write, and
  a stopped run writes one last checkpoint and exits with status 130;
- ``--resume CHECKPOINT [-n STEPS] [--num-threads N]`` continues a run in its own folder
  to ``-n`` steps (by default its own), with its configuration, evaluation env arguments,
  statistics, replay buffer and evaluation history;
- ``<env>/provenance.json``: the command, the git revision it ran at (``-dirty`` when the
  working tree differed) and whether it started from a trained agent or was resumed
  (:func:`write_provenance`), which a shipped model carries (``scripts/ship_model.py``);
- ``--optimize`` trials of PPO draw from :func:`agents.samplers.sample_ppo_params`: the
  Zoo's space with the initial action spread and gSDE added, its discount ranges set for
  the env's control interval.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import inspect
import json
import re
import shlex
import signal
import sys
import zipfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

HYPERPARAMS_DIR = Path(__file__).with_name("hyperparams")
DEFAULT_ENV = "TetherReelResidualRandom-v1"
DEFAULTS = {
    "--env": DEFAULT_ENV,
    "--gym-packages": "tether_env",
    "--seed": "0",
    "--device": "cpu",
    "--eval-freq": "20000",
    "--eval-episodes": "20",
}
"""The Zoo's flags whose defaults this package sets (``--conf-file`` too: ``agents/hyperparams/<algo>.yml``)."""
BASELINES = ("llm:distribution", "lrm:distribution", "taper:distribution")
"""Fixed laws evaluated beside the agent (flown as passive laws), on the same scenarios."""


# -- interrupts ---------------------------------------------------------------------------
class _Interrupts:
    """Ctrl-C and SIGTERM, held back while a file is being written (see :func:`holding_interrupts`)."""

    depth = 0
    pending = False
    received = False


def _interrupt(signum: int, frame: Any) -> None:
    _Interrupts.received = True
    if _Interrupts.depth > 0:
        _Interrupts.pending = True
        return
    raise KeyboardInterrupt


@contextlib.contextmanager
def holding_interrupts() -> Iterator[None]:
    """Write files uninterrupted: a Ctrl-C or SIGTERM that lands inside raises KeyboardInterrupt on leaving.

    An interrupt in the middle of ``torch.save`` leaves a half-written checkpoint and turns
    into another error, so the run would neither stop cleanly nor keep that checkpoint.
    """
    _Interrupts.depth += 1
    try:
        yield
    finally:
        _Interrupts.depth -= 1
    if _Interrupts.depth == 0 and _Interrupts.pending:
        _Interrupts.pending = False
        raise KeyboardInterrupt


def save_checkpoint(model: Any, folder: Path) -> Path:
    """A checkpoint in SB3's ``CheckpointCallback`` naming: model, normalisation statistics, replay buffer."""
    steps = model.num_timesteps
    path = folder / f"rl_model_{steps}_steps.zip"
    with holding_interrupts():
        model.save(str(path))
        venv = model.get_vec_normalize_env()
        if venv is not None:
            venv.save(str(folder / f"rl_model_vecnormalize_{steps}_steps.pkl"))
        if getattr(model, "replay_buffer", None) is not None:
            model.save_replay_buffer(str(folder / f"rl_model_replay_buffer_{steps}_steps.pkl"))
    return path


def checkpoint_steps(checkpoint: Path) -> int:
    """The step count in a checkpoint's name ``rl_model_<steps>_steps.zip``."""
    match = re.fullmatch(r"rl_model_(\d+)_steps\.zip", checkpoint.name)
    if match is None:
        raise SystemExit(f"--resume: {checkpoint} is not named rl_model_<steps>_steps.zip")
    return int(match.group(1))


def keep_evaluations(callback: Any, record: Path, steps: int) -> None:
    """Give SB3's ``EvalCallback`` the evaluations of ``evaluations.npz`` up to ``steps``, and their best."""
    try:
        with np.load(record) as saved:
            kept = saved["timesteps"] <= steps
            timesteps, results = saved["timesteps"][kept].tolist(), saved["results"][kept].tolist()
            lengths = saved["ep_lengths"][kept].tolist()
    except (OSError, EOFError, ValueError, KeyError, zipfile.BadZipFile) as error:  # none yet, or cut mid-write
        print(f"--resume: the Zoo's evaluation record {record} is not kept ({error})", flush=True)
        return
    callback.evaluations_timesteps, callback.evaluations_results, callback.evaluations_length = (
        timesteps, results, lengths)
    if callback.evaluations_results:
        callback.best_mean_reward = float(np.max(np.mean(callback.evaluations_results, axis=1)))


def checkpoint_sibling(checkpoint: Path, kind: str) -> Path:
    """``rl_model_<kind>_<steps>_steps.pkl`` beside ``rl_model_<steps>_steps.zip``."""
    return checkpoint.with_name(checkpoint.name.replace("rl_model_", f"rl_model_{kind}_").replace(".zip", ".pkl"))


# -- the experiment manager ---------------------------------------------------------------
def _manager_class() -> type:
    """:class:`TetherExperimentManager`, defined on first use: the Zoo is an optional extra."""
    from rl_zoo3.exp_manager import ExperimentManager
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecEnv, VecFrameStack, VecNormalize

    from tether_env.sb3 import TetherReelVecEnv

    from .callbacks import EpisodeObjectiveLogger, ObjectiveRecord, ValidationVecEnv, validation_scenarios

    class WholeCheckpoint(CheckpointCallback):
        """SB3's checkpoint, written with interrupts held (:func:`holding_interrupts`)."""

        def _on_step(self) -> bool:
            with holding_interrupts():
                return super()._on_step()

    class BestStatistics(BaseCallback):
        """The normalisation statistics of each new best model, ``best_model.vecnormalize.pkl`` beside it.

        The Zoo saves them to ``<env>/vecnormalize.pkl``, which the final model's overwrite
        at the end of the run: ``best_model.zip`` would be flown with other statistics than
        its evaluation's.
        """

        def __init__(self, folder: Path) -> None:
            super().__init__()
            self.folder = folder

        def _on_step(self) -> bool:
            venv = self.model.get_vec_normalize_env()
            if venv is not None:
                with holding_interrupts():
                    venv.save(str(self.folder / "best_model.vecnormalize.pkl"))
            return True

    class TetherExperimentManager(ExperimentManager):
        """The Zoo's ``ExperimentManager`` with this package's envs, evaluation and checkpoints (module docstring).

        Parameters
        ----------
        *args, **kwargs
            The Zoo's ``ExperimentManager`` arguments.
        resume : Path, optional
            A checkpoint ``<run>/rl_model_<steps>_steps.zip`` to continue in ``<run>``.
        """

        def __init__(self, *args: Any, resume: Path | None = None, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            if kwargs.get("vec_env_type", "dummy") == "dummy":
                self.vec_env_class = TetherReelVecEnv
            self.resume = resume
            self.interrupted = False
            if resume is not None:
                self.monitor_kwargs["override_existing"] = False  # the training episodes' record goes on
                self.save_path = str(resume.parent)
                self.params_path = f"{self.save_path}/{self.env_name}"
                self.trained_agent, self.continue_training = str(resume), True

        def _save_config(self, saved_hyperparams: dict[str, Any]) -> None:
            """The Zoo's ``config.yml``, ``args.yml`` and ``command.txt``, and :data:`PROVENANCE` beside them."""
            super()._save_config(saved_hyperparams)
            # The Zoo joins the command line with spaces, which drops the quotes that
            # ``--env-kwargs observation:"'privileged'"`` needs; quoted, it pastes back into a shell.
            (Path(self.params_path) / "command.txt").write_text(shlex.join(sys.orig_argv))
            write_provenance(Path(self.params_path), self.resume, self.trained_agent or None)

        # hyperparameters
        def read_hyperparameters(self) -> tuple[dict[str, Any], dict[str, Any]]:
            """The Zoo's, and the file's ``eval_env_kwargs``: the env arguments its evaluations fly.

            Where the command line names neither ``--env-kwargs`` nor ``--eval-env-kwargs``,
            the evaluations fly the file's ``eval_env_kwargs``, else its ``env_kwargs`` (the
            Zoo then flew the env's defaults, whatever the file's ``env_kwargs``); ``args.yml``
            records them. Either flag replaces the file's pair, as ``--env-kwargs`` replaces
            its ``env_kwargs`` in the Zoo.
            """
            hyperparams, saved = super().read_hyperparameters()
            from_file = hyperparams.pop("eval_env_kwargs", None)
            if self._eval_env_kwargs_args is None and not self.env_kwargs:
                self.eval_env_kwargs = dict(from_file if from_file is not None else hyperparams.get("env_kwargs", {}))
                self.args.eval_env_kwargs = self.eval_env_kwargs
            return hyperparams, saved

        # envs
        def create_envs(self, n_envs: int, eval_env: bool = False, no_log: bool = False) -> VecEnv:
            """The Zoo's training envs; for evaluation the pinned scenarios, return ``-J``."""
            if not eval_env:
                return super().create_envs(n_envs, eval_env=False, no_log=no_log)
            env_id = self.env_name.gym_id
            scenarios = validation_scenarios(env_id, self.eval_env_kwargs, self.n_eval_episodes)
            self.n_eval_episodes = len(scenarios)
            env: VecEnv = ValidationVecEnv(env_id, self.eval_env_kwargs, scenarios, n_envs, self.env_wrapper)
            if self.vec_env_wrapper is not None:
                env = self.vec_env_wrapper(env)
            env = self._maybe_normalize(env, eval_env=True)
            if self.frame_stack is not None:
                env = VecFrameStack(env, self.frame_stack)
            return env

        def _maybe_normalize(self, env: VecEnv, eval_env: bool) -> VecEnv:
            """The Zoo's, but a resumed run's training envs take their checkpoint's statistics."""
            if self.resume is None or eval_env or not self.normalize:
                return super()._maybe_normalize(env, eval_env)
            stats = checkpoint_sibling(self.resume, "vecnormalize")
            if not stats.is_file():
                raise SystemExit(f"--resume: normalisation statistics missing: {stats}")
            env = VecNormalize.load(str(stats), env)
            env.training = True
            return env

        def _load_pretrained_agent(self, hyperparams: dict[str, Any], env: VecEnv) -> Any:
            """The Zoo's, and a resumed checkpoint's replay buffer."""
            model = super()._load_pretrained_agent(hyperparams, env)
            buffer = checkpoint_sibling(self.resume, "replay_buffer") if self.resume is not None else None
            if buffer is not None and buffer.is_file() and hasattr(model, "load_replay_buffer"):
                model.load_replay_buffer(str(buffer))
            return model

        # callbacks
        def create_callbacks(self) -> None:
            """The Zoo's, the checkpoints whole and complete, J recorded after every evaluation."""
            super().create_callbacks()
            for i, callback in enumerate(self.callbacks):
                if type(callback) is CheckpointCallback:
                    self.callbacks[i] = WholeCheckpoint(
                        save_freq=callback.save_freq, save_path=self.save_path, name_prefix="rl_model",
                        save_replay_buffer=True, save_vecnormalize=True, verbose=callback.verbose,
                    )
                elif isinstance(callback, EvalCallback):
                    callback.warn = False  # the evaluation env has no Monitor, on purpose (ValidationVecEnv)
                    steps = checkpoint_steps(self.resume) if self.resume is not None else None
                    record = ObjectiveRecord(Path(self.save_path), self.env_name.gym_id, self.eval_env_kwargs,
                                             BASELINES, resume_steps=steps)
                    callback.callback, record.parent = record, callback
                    callback.callback_on_new_best = BestStatistics(Path(self.save_path))
                    callback.callback_on_new_best.parent = callback
                    if steps is not None:
                        keep_evaluations(callback, Path(self.save_path) / "evaluations.npz", steps)
            self.callbacks.append(EpisodeObjectiveLogger())

        # studies
        @property
        def control_interval_s(self) -> float:
            """The training env's control interval [s]: its arguments', else its id's, else the env's default."""
            import gymnasium as gym

            from tether_env.env import TetherReelEnv

            default = inspect.signature(TetherReelEnv).parameters["control_interval_s"].default
            registered = gym.spec(self.env_name.gym_id).kwargs
            return float(self.env_kwargs.get("control_interval_s", registered.get("control_interval_s", default)))

        def objective(self, trial: Any) -> float:
            """The Zoo's trial, with this package's search space where it has one (:mod:`agents.samplers`)."""
            from rl_zoo3 import hyperparams_opt

            from .samplers import SAMPLERS

            zoo_sampler = hyperparams_opt.HYPERPARAMS_SAMPLER[self.algo]
            sampler = zoo_sampler
            if self.algo in SAMPLERS:
                sampler = functools.partial(SAMPLERS[self.algo], control_interval_s=self.control_interval_s)
            # The Zoo reads its samplers from this table at each trial; ours stands in for the trial.
            hyperparams_opt.HYPERPARAMS_SAMPLER[self.algo] = sampler
            try:
                return super().objective(trial)
            finally:
                hyperparams_opt.HYPERPARAMS_SAMPLER[self.algo] = zoo_sampler

        # training
        def learn(self, model: Any) -> None:
            """Train to ``n_timesteps`` (a resumed run from its count); Ctrl-C or SIGTERM stop with a checkpoint."""
            _Interrupts.depth, _Interrupts.pending, _Interrupts.received = 0, False, False
            signal.signal(signal.SIGINT, _interrupt)  # a background job starts with SIGINT ignored
            signal.signal(signal.SIGTERM, _interrupt)
            kwargs: dict[str, Any] = {"callback": self.callbacks}
            if self.log_interval > -1:
                kwargs["log_interval"] = self.log_interval
            remaining = self.n_timesteps - (model.num_timesteps if self.resume is not None else 0)
            try:
                if remaining > 0:
                    model.learn(remaining, reset_num_timesteps=self.resume is None, **kwargs)
            except KeyboardInterrupt:
                self.interrupted = True
            self.interrupted = self.interrupted or _Interrupts.received
            try:
                with holding_interrupts():  # a second Ctrl-C waits for the last files
                    path = save_checkpoint(model, Path(self.save_path))
                    print(f"{'stopped' if self.interrupted else 'finished'} at {model.num_timesteps} steps; "
                          f"checkpoint {path}", flush=True)
            except KeyboardInterrupt:
                pass  # it came once every file was written
            for callback in self.callbacks[:1]:
                callback.on_training_end()  # the progress bar, when it is first
            with contextlib.suppress(EOFError):
                model.env.close()

        def save_trained_model(self, model: Any) -> None:
            """The Zoo's final model and statistics, written whole."""
            with holding_interrupts():
                super().save_trained_model(model)

    return TetherExperimentManager


PROVENANCE = "provenance.json"
"""A run's record of what made it, in its ``<env>`` folder (:func:`write_provenance`)."""


REPOSITORY = Path(__file__).resolve().parent.parent


def git_revision(root: Path = REPOSITORY) -> str | None:
    """The commit checked out at ``root``, ``-dirty`` appended when a file differs from it; None outside git."""
    import subprocess

    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, check=True).stdout.strip()

    try:
        revision = git("rev-parse", "HEAD")
        changed = git("status", "--porcelain")  # untracked files count: an uncommitted module trains too
    except (OSError, subprocess.CalledProcessError):
        return None
    return revision + ("-dirty" if changed else "")


def write_provenance(env_folder: Path, resume: Path | None, trained_agent: str | None) -> None:
    """Record in ``<env>/provenance.json`` the command, git revision and starting model of a run.

    ``command`` is the Zoo's ``command.txt`` (the process's own command line),
    ``git_revision`` that of :func:`git_revision`, ``trained_agent`` the ``-i`` model a run
    started from. A resumed run keeps its first record and adds ``resumed_from`` (its
    first checkpoint) and each resume's command and revision under ``resumes``. Written
    here because the Zoo records the command but not the code it ran.
    """
    path = env_folder / PROVENANCE
    now = {"command": (env_folder / "command.txt").read_text().strip(), "git_revision": git_revision()}
    if resume is not None and path.is_file():
        record = json.loads(path.read_text())
        record["resumed_from"] = record.get("resumed_from") or resume.name
        record.setdefault("resumes", []).append({"checkpoint": resume.name, **now})
    else:
        record = {**now, "trained_agent": None if resume is not None else trained_agent,
                  "resumed_from": None if resume is None else resume.name}
    path.write_text(json.dumps(record, indent=1) + "\n")


def experiment(algo: str = "ppo", env_id: str = DEFAULT_ENV, *, log_folder: str | Path = "logs",
               hyperparams: dict[str, Any] | None = None, env_kwargs: dict[str, Any] | None = None,
               seed: int = 0, device: str = "cpu", **kwargs: Any) -> Any:
    """The experiment manager ``python train.py`` builds, from Python (benchmarks, tests).

    ``kwargs`` are the Zoo's ``ExperimentManager`` arguments (``n_timesteps``,
    ``eval_freq``, ``save_freq``, ``verbose``, ...); ``setup_experiment()`` returns the model.
    """
    manager_class = _manager_class()
    args = argparse.Namespace(algo=algo, env=env_id, seed=seed)
    kwargs = {"eval_freq": -1, "verbose": 0, "config": str(HYPERPARAMS_DIR / f"{algo}.yml"), **kwargs}
    return manager_class(args, algo, env_id, str(log_folder), hyperparams=hyperparams, env_kwargs=env_kwargs,
                         seed=seed, device=device, **kwargs)


def run_steps(env_folder: Path) -> int:
    """The steps a run was asked to train: its ``-n`` (``<env>/args.yml``), else its file's ``n_timesteps``."""
    args = yaml.unsafe_load((env_folder / "args.yml").read_text())
    if int(args.get("n_timesteps") or -1) > 0:
        return int(args["n_timesteps"])
    return int(yaml.unsafe_load((env_folder / "config.yml").read_text())["n_timesteps"])


def resume_arguments(checkpoint: Path, n_timesteps: int | None) -> list[str]:
    """The Zoo flags of the run a checkpoint belongs to (its saved ``args.yml`` and ``config.yml``)."""
    run = checkpoint.parent
    saved = [p.parent for p in run.glob("*/args.yml")]
    if not checkpoint.is_file() or len(saved) != 1:
        raise SystemExit(f"--resume: {checkpoint} is not a checkpoint of a run folder (with <env>/args.yml)")
    args = yaml.unsafe_load((saved[0] / "args.yml").read_text())  # the Zoo writes an OrderedDict
    config = yaml.unsafe_load((saved[0] / "config.yml").read_text())
    if n_timesteps is None:
        n_timesteps = run_steps(saved[0])
    out = ["--algo", args["algo"], "--env", args["env"], "--seed", str(args["seed"]), "--device", str(args["device"]),
           "-f", str(args["log_folder"]), "--eval-freq", str(args["eval_freq"]),
           "--eval-episodes", str(args["eval_episodes"]), "--save-freq", str(args["save_freq"]),
           "--vec-env", args["vec_env"], "--conf-file", str(args["conf_file"]),
           "--gym-packages", *args["gym_packages"],
           "-n", str(n_timesteps)]
    out += ["--hyperparams", *(f"{k}:{v!r}" for k, v in config.items())]  # the run's resolved hyperparameters
    if args.get("env_kwargs"):
        out += ["--env-kwargs", *(f"{k}:{v!r}" for k, v in args["env_kwargs"].items())]
    if args.get("eval_env_kwargs"):
        out += ["--eval-env-kwargs", *(f"{k}:{v!r}" for k, v in args["eval_env_kwargs"].items())]
    if args.get("tensorboard_log"):
        out += ["-tb", str(args["tensorboard_log"])]
    return out


def zoo_arguments(argv: Sequence[str]) -> tuple[list[str], Path | None]:
    """The Zoo's command line for ``python train.py ARGV`` (our defaults first), and a checkpoint to resume."""
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--algo", default="ppo")
    parser.add_argument("--resume", type=Path, default=None)
    parser.add_argument("-n", "--n-timesteps", type=int, default=None)
    parser.add_argument("--num-threads", type=int, default=None)
    known, _ = parser.parse_known_args(argv)
    rest = [a for a in argv if not (a == "--resume" or (known.resume is not None and a == str(known.resume)))]
    if known.resume is not None:
        if any(a in ("-i", "--trained-agent") or a.startswith("--trained-agent=") for a in argv):
            raise SystemExit("--resume and -i/--trained-agent exclude each other: --resume continues a run in its "
                             "folder, -i starts a new run from a trained model")
        resume = known.resume.resolve()
        threads = [] if known.num_threads is None else ["--num-threads", str(known.num_threads)]  # this machine's
        return resume_arguments(resume, known.n_timesteps) + threads, resume
    defaults = [x for flag, value in DEFAULTS.items() for x in (flag, value)]
    return ["--conf-file", str(HYPERPARAMS_DIR / f"{known.algo}.yml"), *defaults, *rest], None


def main(argv: Sequence[str] | None = None) -> int:
    """Train (see the module docstring). Returns 0, or 130 after Ctrl-C or SIGTERM (a checkpoint saved)."""
    import rl_zoo3.train

    argv = list(sys.argv[1:] if argv is None else argv)
    if "-h" in argv or "--help" in argv:
        print("python train.py: the RL Zoo's train script with this package's defaults "
              f"({' '.join(f'{k} {v}' for k, v in DEFAULTS.items())}, --conf-file agents/hyperparams/<algo>.yml), "
              "and --resume CHECKPOINT [-n STEPS]: continue a run in its folder.\n")
    zoo_argv, resume = zoo_arguments(argv)
    managers: list[Any] = []
    manager_class = _manager_class()

    def make_manager(*args: Any, **kwargs: Any) -> Any:
        managers.append(manager_class(*args, resume=resume, **kwargs))
        return managers[-1]

    # The Zoo's train() builds its ExperimentManager by this module-level name: swapping the
    # class keeps every flag and behaviour of the Zoo's script without copying it.
    saved_argv, saved_class = sys.argv, rl_zoo3.train.ExperimentManager
    sys.argv = ["python train.py", *zoo_argv]
    rl_zoo3.train.ExperimentManager = make_manager  # type: ignore[assignment,misc]
    try:
        rl_zoo3.train.train()
    finally:
        sys.argv, rl_zoo3.train.ExperimentManager = saved_argv, saved_class  # type: ignore[misc]
    return 130 if managers and managers[-1].interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
