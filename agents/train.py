"""Train a Stable-Baselines3 agent on the tether reel: ``python train.py --algo ppo``.

The flags follow the RL Zoo's names. Hyperparameters come from
``agents/hyperparams/<algo>.yml``, keyed by env id, and ``--hyperparams`` overrides them
(``key:value`` pairs, values read as YAML, or the path of a YAML file). Besides the
algorithm's own arguments the YAML may hold ``n_timesteps``, ``policy``, ``n_envs``,
``normalize`` (``true`` or VecNormalize's arguments), ``env_wrapper`` (a reward transform
of :mod:`tether_env.wrappers`) and ``env_kwargs``; learning rates may be ``lin_<value>``
(linear decay to zero).

A run writes to ``<log-folder>/<algo>/<env>_<n>/``:

- ``config.json``: the resolved configuration, seed, env arguments, command and git revision;
- ``final_model.zip`` and ``best_model.zip`` (by the evaluation's mean J), each with its
  ``*.vecnormalize.pkl`` normalisation statistics;
- ``checkpoints/rl_model_<steps>_steps.zip`` with ``rl_model_vecnormalize_<steps>_steps.pkl``
  (and the replay buffer of off-policy algorithms) every ``--save-freq`` steps, on Ctrl-C
  and at the end;
- ``evaluations.json``: every evaluation's J and metrics, beside the baselines';
- TensorBoard logs (``tensorboard --logdir <run>``): SB3's, J and each objective term of
  finished training episodes (``episode/``), and the evaluations (``eval/``).

The evaluation flies the first ``--eval-episodes`` scenarios of the validation set
(:mod:`agents.scenarios`) with the current policy (deterministic) and, once, the
distribution-wide designs of the fixed laws as passive laws on the same scenarios.
``--resume PATH`` continues a run from one of its checkpoints to the requested step count.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

import tether_env  # noqa: F401  (registers the envs)

from .trained import ALGORITHMS, algorithm_class

HYPERPARAMS_DIR = Path(__file__).with_name("hyperparams")
SPECIAL_KEYS = ("n_timesteps", "policy", "n_envs", "normalize", "env_wrapper", "env_kwargs")
"""Hyperparameter keys read by this script rather than passed to the algorithm."""
BASELINES = ("llm:distribution", "lrm:distribution", "taper:distribution")
"""Fixed laws evaluated beside the agent (flown as passive laws), on the same scenarios."""


# -- configuration -------------------------------------------------------------------------
def parse_pairs(items: Sequence[str] | None, flag: str) -> dict[str, Any]:
    """``key:value`` pairs (values as YAML), or one YAML file path, into a dict."""
    out: dict[str, Any] = {}
    for item in items or ():
        if ":" not in item and Path(item).is_file():
            loaded = yaml.safe_load(Path(item).read_text()) or {}
            if not isinstance(loaded, dict):
                raise ValueError(f"{flag}: {item} must hold a mapping")
            out.update(loaded)
            continue
        key, sep, value = item.partition(":")
        if not sep or not key:
            raise ValueError(f"{flag} expects key:value pairs or a YAML file, got {item!r}")
        out[key] = yaml.safe_load(value)  # numbers, booleans, lists, dicts
    return out


def load_hyperparams(algo: str, env_id: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """The algorithm's hyperparameters for an env id, with overrides applied."""
    path = HYPERPARAMS_DIR / f"{algo}.yml"
    table = yaml.safe_load(path.read_text()) or {}
    if env_id in table:
        params = dict(table[env_id])
    elif "default" in table:
        params = dict(table["default"])
    else:
        raise ValueError(f"no hyperparameters for {env_id} in {path}")
    params.update(overrides)
    return params


def linear_schedule(initial: float) -> Callable[[float], float]:
    """A learning rate decaying linearly from ``initial`` to zero over training."""

    def schedule(progress_remaining: float) -> float:
        return progress_remaining * initial

    return schedule


def algorithm_kwargs(params: dict[str, Any]) -> dict[str, Any]:
    """The algorithm's constructor arguments: everything but :data:`SPECIAL_KEYS`, schedules resolved."""
    kwargs = {k: v for k, v in params.items() if k not in SPECIAL_KEYS}
    for key in ("learning_rate", "clip_range"):
        value = kwargs.get(key)
        if isinstance(value, str) and value.startswith("lin_"):
            kwargs[key] = linear_schedule(float(value[4:]))
    if "policy_kwargs" in kwargs and isinstance(kwargs["policy_kwargs"], dict):
        kwargs["policy_kwargs"] = resolve_policy_kwargs(kwargs["policy_kwargs"])
    if "action_noise" in kwargs:
        kwargs["action_noise"] = make_action_noise(kwargs["action_noise"])
    return kwargs


def resolve_policy_kwargs(policy_kwargs: dict[str, Any]) -> dict[str, Any]:
    """Activation functions given by name (``activation_fn: tanh``)."""
    import torch

    out = dict(policy_kwargs)
    if isinstance(out.get("activation_fn"), str):
        out["activation_fn"] = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "elu": torch.nn.ELU}[
            out["activation_fn"].lower()
        ]
    return out


def make_action_noise(spec: Any) -> Any:
    """Gaussian action noise from ``{"normal": sigma}`` (off-policy algorithms)."""
    from stable_baselines3.common.noise import NormalActionNoise

    if isinstance(spec, dict) and "normal" in spec:
        return NormalActionNoise(mean=np.zeros(1), sigma=float(spec["normal"]) * np.ones(1))
    raise ValueError(f"action_noise must be {{'normal': sigma}}, got {spec!r}")


def git_revision() -> str:
    """The repository's commit (with ``-dirty`` for uncommitted changes), or ``unknown``."""
    root = Path(__file__).resolve().parent.parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=root, capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def next_run_dir(log_folder: Path, algo: str, env_id: str) -> Path:
    """``<log_folder>/<algo>/<env_id>_<n>`` with ``n`` one past the highest existing run."""
    parent = log_folder / algo
    parent.mkdir(parents=True, exist_ok=True)
    numbers = [
        int(p.name.rsplit("_", 1)[1])
        for p in parent.glob(f"{env_id}_*")
        if p.is_dir() and p.name.rsplit("_", 1)[1].isdigit()
    ]
    run = parent / f"{env_id}_{max(numbers, default=0) + 1}"
    run.mkdir()
    return run


# -- environments --------------------------------------------------------------------------
def make_env_fn(env_id: str, env_kwargs: dict[str, Any], wrapper: str | None) -> Callable[[], gym.Env]:
    """A picklable constructor of an env of the batch (:func:`tether_env.vector.batchable_env`), reward transformed."""
    from stable_baselines3.common.monitor import Monitor

    from tether_env.registration import ENV_KWARGS
    from tether_env.vector import batchable_env
    from tether_env.wrappers import REWARD_WRAPPERS

    if wrapper is not None and wrapper not in REWARD_WRAPPERS:
        raise ValueError(f"env_wrapper must be one of {sorted(REWARD_WRAPPERS)}, got {wrapper!r}")
    if env_id not in ENV_KWARGS:
        raise ValueError(f"env must be one of {list(ENV_KWARGS)}, got {env_id!r}")

    def thunk() -> gym.Env:
        env: gym.Env = batchable_env(**{**ENV_KWARGS[env_id], **env_kwargs})
        if wrapper is not None:
            env = REWARD_WRAPPERS[wrapper](env)
        return Monitor(env)

    return thunk


def make_vec_env(env_id: str, env_kwargs: dict[str, Any], wrapper: str | None, n_envs: int, seed: int) -> Any:
    """``n_envs`` envs whose physics steps in one batch over the cores (:class:`tether_env.sb3.TetherReelVecEnv`)."""
    from tether_env.sb3 import TetherReelVecEnv

    venv = TetherReelVecEnv([make_env_fn(env_id, env_kwargs, wrapper) for _ in range(n_envs)])
    venv.seed(seed)
    return venv


# -- callbacks -----------------------------------------------------------------------------
def make_callbacks(run_dir: Path, config: dict[str, Any], eval_freq: int, save_freq: int, eval_episodes: int) -> list:
    """The episode logger, the checkpointer and the evaluation (SB3 callbacks)."""
    from stable_baselines3.common.callbacks import CheckpointCallback

    from .callbacks import EpisodeObjectiveLogger, ObjectiveEvaluation

    class UninterruptedCheckpoint(CheckpointCallback):
        def _on_step(self) -> bool:
            with holding_interrupts():
                return super()._on_step()

    checkpoint = UninterruptedCheckpoint(
        save_freq=max(1, save_freq // max(1, config["n_envs"])) if save_freq > 0 else 10**12,
        save_path=str(run_dir / "checkpoints"),
        name_prefix="rl_model",
        save_replay_buffer=True,
        save_vecnormalize=True,
    )
    evaluation = ObjectiveEvaluation(
        config["env"], config["env_kwargs"], run_dir, eval_freq=eval_freq, n_scenarios=eval_episodes,
        baselines=BASELINES, save_best=save_model, resume=config["resumed_from"] is not None,
    )
    return [EpisodeObjectiveLogger(), checkpoint, evaluation]


class _Interrupts:
    """Ctrl-C and SIGTERM, held back while a file is being written (see :func:`holding_interrupts`)."""

    depth = 0
    pending = False


def _interrupt(signum: int, frame: Any) -> None:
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


def close_envs(venv: Any, *, interrupted: bool) -> None:
    """Close the training envs; after an interrupt, stop their worker processes instead.

    An interrupt can land while the vector env waits for its workers' step results, and
    a graceful close would then wait for a reply that was already consumed.
    """
    if not interrupted:
        venv.close()
        return
    inner = venv
    while hasattr(inner, "venv"):  # VecNormalize and other wrappers
        inner = inner.venv
    for process in getattr(inner, "processes", []):
        process.terminate()


def save_model(model: Any, path: Path, stats_path: Path | None = None) -> None:
    """Save a model and its normalisation statistics (at ``stats_path``, ``<stem>.vecnormalize.pkl`` by default)."""
    with holding_interrupts():
        model.save(str(path))
        venv = model.get_vec_normalize_env()
        if venv is not None:
            venv.save(str(stats_path or path.with_name(path.stem + ".vecnormalize.pkl")))


def save_checkpoint(model: Any, run_dir: Path) -> Path:
    """A checkpoint in the CheckpointCallback's naming (model, statistics, replay buffer)."""
    folder = run_dir / "checkpoints"
    folder.mkdir(parents=True, exist_ok=True)
    steps = model.num_timesteps
    path = folder / f"rl_model_{steps}_steps.zip"
    with holding_interrupts():
        save_model(model, path, folder / f"rl_model_vecnormalize_{steps}_steps.pkl")
        if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
            model.save_replay_buffer(str(folder / f"rl_model_replay_buffer_{steps}_steps.pkl"))
    return path


def load_trained_agent(cls: Any, path: Path, venv: Any, params: dict[str, Any], normalize: Any,
                       args: argparse.Namespace, run_dir: Path,
                       reset_log_std: float | None = None) -> tuple[Any, Any]:
    """A trained model to train further in a new run (``-i/--trained-agent``, as in the RL Zoo).

    Its normalisation statistics (found as :func:`agents.trained.load_trained` finds them)
    keep updating; the algorithm's hyperparameters are the current ones except the
    network's (``policy_kwargs``), which stay the model's; ``reset_log_std`` (a
    ``log_std_init`` given in ``--hyperparams``, not the file's) resets its exploration
    noise (the log standard deviation of every action).
    """
    from stable_baselines3.common.vec_env import VecNormalize

    from .trained import _sibling

    if not path.is_file():
        raise SystemExit(f"--trained-agent: no model at {path}")
    if normalize:
        stats = _sibling(path, ".vecnormalize.pkl", "vecnormalize.pkl")
        if stats is None:
            raise SystemExit(f"--trained-agent: normalisation statistics missing beside {path}")
        venv = VecNormalize.load(str(stats), venv)
        venv.training = True
    kwargs = algorithm_kwargs(params)
    kwargs.pop("policy_kwargs", None)
    model = cls.load(str(path), env=venv, device=args.device, seed=args.seed, tensorboard_log=str(run_dir),
                     verbose=args.verbose, **kwargs)
    model.set_random_seed(args.seed)  # the envs and the action space, as a new model's constructor does
    if reset_log_std is not None:
        import torch

        log_std = getattr(model.policy, "log_std", None)
        if not isinstance(log_std, torch.nn.Parameter):
            raise ValueError(f"log_std_init with --trained-agent needs a policy with a state-independent "
                             f"log_std (ppo, a2c, recurrentppo), not {type(model).__name__}")
        with torch.no_grad():
            log_std.fill_(float(reset_log_std))
    return model, venv


# -- command line ------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    """The command line, with the RL Zoo's flag names."""
    p = argparse.ArgumentParser(prog="python train.py",
                                description="Train a Stable-Baselines3 agent on the tether reel.")
    p.add_argument("--algo", choices=ALGORITHMS, default="ppo", help="reinforcement-learning algorithm")
    p.add_argument("--env", default="TetherReelResidualRandom-v1", help="registered env id")
    p.add_argument("--env-kwargs", nargs="*", default=None,
                   help="env arguments as key:value pairs (values as YAML), over the hyperparameter file's")
    p.add_argument("-n", "--n-timesteps", type=int, default=-1, help="training steps (-1: the hyperparameter file's)")
    p.add_argument("--seed", type=int, default=0, help="seed of the algorithm, the envs and torch")
    p.add_argument("--n-envs", type=int, default=-1, help="parallel envs (-1: the hyperparameter file's)")
    p.add_argument("-params", "--hyperparams", nargs="*", default=None,
                   help="override hyperparameters: key:value pairs (values as YAML) or a YAML file")
    p.add_argument("-f", "--log-folder", type=Path, default=Path("logs"), help="runs go to <folder>/<algo>/<env>_<n>/")
    p.add_argument("--eval-freq", type=int, default=20_000,
                   help="evaluate every this many steps (<= 0: never; default 20000)")
    p.add_argument("--eval-episodes", type=int, default=20,
                   help="scenarios of the validation set flown at each evaluation (randomised envs)")
    p.add_argument("--save-freq", type=int, default=-1, help="checkpoint every this many steps (<= 0: only at the end)")
    p.add_argument("--resume", type=Path, default=None, help="continue from this checkpoint .zip to --n-timesteps")
    p.add_argument("-i", "--trained-agent", type=Path, default=None,
                   help="start from this trained model .zip (and its statistics) in a new run folder")
    p.add_argument("--device", default="cpu", help="torch device: cpu, cuda or auto")
    p.add_argument("--no-progress-bar", action="store_true", help="no progress bar (for logs and tests)")
    p.add_argument("-v", "--verbose", type=int, default=0, help="SB3 verbosity (0, 1 or 2)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Train (see the module docstring). Returns 0, or 130 after Ctrl-C or SIGTERM (checkpoint saved)."""
    args = build_parser().parse_args(argv)
    argv_list = list(argv) if argv is not None else sys.argv[1:]
    overrides = parse_pairs(args.hyperparams, "--hyperparams")
    params = load_hyperparams(args.algo, args.env, overrides)
    env_kwargs = dict(params.get("env_kwargs") or {})
    env_kwargs.update(parse_pairs(args.env_kwargs, "--env-kwargs"))
    n_timesteps = int(args.n_timesteps if args.n_timesteps > 0 else params.get("n_timesteps", 100_000))
    n_envs = int(args.n_envs if args.n_envs > 0 else params.get("n_envs", 1))
    wrapper = params.get("env_wrapper")
    normalize = params.get("normalize", False)

    if args.resume is not None and args.trained_agent is not None:
        raise SystemExit("--resume and --trained-agent exclude each other: resume continues a run, "
                         "--trained-agent starts a new one")
    if args.resume is not None:
        resume = args.resume.resolve()
        if not resume.is_file():
            raise SystemExit(f"--resume: no checkpoint at {resume}")
        run_dir = resume.parent.parent if resume.parent.name == "checkpoints" else resume.parent
        saved = json.loads((run_dir / "config.json").read_text())
        if saved["algo"] != args.algo:
            raise SystemExit(f"--resume: the checkpoint was trained with {saved['algo']}, not {args.algo}")
        params, env_kwargs, n_envs = saved["hyperparams"], saved["env_kwargs"], saved["n_envs"]
        wrapper, normalize = params.get("env_wrapper"), params.get("normalize", False)
    else:
        run_dir = next_run_dir(args.log_folder, args.algo, args.env)
    config = {
        "algo": args.algo,
        "env": args.env,
        "env_kwargs": env_kwargs,
        "n_timesteps": n_timesteps,
        "n_envs": n_envs,
        "seed": args.seed,
        "hyperparams": params,
        "device": args.device,
        "eval_freq": args.eval_freq,
        "eval_episodes": args.eval_episodes,
        "save_freq": args.save_freq,
        "command": "python train.py " + shlex.join(argv_list),
        "git_revision": git_revision(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "resumed_from": str(args.resume) if args.resume is not None else None,
        "trained_agent": str(args.trained_agent) if args.trained_agent is not None else None,
    }
    (run_dir / "config.json").write_text(json.dumps(config, indent=2, default=str) + "\n")
    print(f"run folder: {run_dir}", flush=True)

    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecNormalize

    set_random_seed(args.seed)
    venv = make_vec_env(args.env, env_kwargs, wrapper, n_envs, args.seed)
    cls = algorithm_class(args.algo)
    if args.resume is not None:
        stats = args.resume.with_name(args.resume.name.replace("rl_model_", "rl_model_vecnormalize_")
                                      .replace(".zip", ".pkl"))
        if normalize:
            if not stats.is_file():
                raise SystemExit(f"--resume: normalisation statistics missing: {stats}")
            venv = VecNormalize.load(str(stats), venv)
            venv.training = True
        model = cls.load(str(args.resume), env=venv, device=args.device)
        buffer = args.resume.with_name(args.resume.name.replace("rl_model_", "rl_model_replay_buffer_")
                                       .replace(".zip", ".pkl"))
        if buffer.is_file() and hasattr(model, "load_replay_buffer"):
            model.load_replay_buffer(str(buffer))
    elif args.trained_agent is not None:
        model, venv = load_trained_agent(cls, args.trained_agent, venv, params, normalize, args, run_dir,
                                         reset_log_std=(overrides.get("policy_kwargs") or {}).get("log_std_init"))
    else:
        if normalize:
            normalize_kwargs: dict[str, Any] = {"norm_reward": False}
            normalize_kwargs.update(normalize if isinstance(normalize, dict) else {})
            venv = VecNormalize(venv, **normalize_kwargs)
        model = cls(params.get("policy", "MlpPolicy"), venv, seed=args.seed, device=args.device,
                    tensorboard_log=str(run_dir), verbose=args.verbose, **algorithm_kwargs(params))
    callbacks = make_callbacks(run_dir, config, args.eval_freq, args.save_freq, args.eval_episodes)
    remaining = n_timesteps - (model.num_timesteps if args.resume is not None else 0)
    status = 0
    # Ctrl-C, and a scheduler's SIGTERM, stop the run with a checkpoint (a shell that starts a
    # job in the background leaves SIGINT ignored, so the handlers are set here)
    _Interrupts.depth, _Interrupts.pending = 0, False
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    t0 = time.perf_counter()
    try:
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=not args.no_progress_bar,
                        reset_num_timesteps=args.resume is None, tb_log_name="tb")
    except KeyboardInterrupt:
        status = 130
        print("\ninterrupted: saving a checkpoint", flush=True)
    wall = time.perf_counter() - t0
    try:
        with holding_interrupts():  # a second Ctrl-C waits for the last files
            path = save_checkpoint(model, run_dir)
            if status == 0:
                save_model(model, run_dir / "final_model.zip")
            config.update({"trained_timesteps": int(model.num_timesteps), "wall_time_s": round(wall, 1),
                           "finished": status == 0, "cpu_count": os.cpu_count()})
            (run_dir / "config.json").write_text(json.dumps(config, indent=2, default=str) + "\n")
    except KeyboardInterrupt:
        pass  # it came once every file was written: the run's status stands
    close_envs(venv, interrupted=status != 0)
    print(f"{'finished' if status == 0 else 'stopped'} at {model.num_timesteps} steps in {wall:.0f} s; "
          f"checkpoint {path}", flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
