"""PPO training throughput of this checkout against an earlier commit, measured side by side in one run.

Run ``python benchmarks/bench_against.py [--baseline dc997bf] [--beads 100 25] [--envs 1 4 16]
[--steps 8192] [--repeats R] [--json PATH]``. It unpacks the baseline commit (``git archive``) into a
scratch folder and, for each bead count, times PPO's ``learn`` (rollouts and gradient
updates, no evaluation callback) there and here in turn, each in a fresh process with its
own package on the path:

- the baseline at its default of one env: ``TetherReelRandom-v0`` with its default PPO
  hyperparameters and env arguments (``agents/hyperparams/ppo.yml`` of that commit), less
  its spring switch (``action="taper"``, ``passive_law="taper:distribution"``, which does
  not change the physics' cost);
- this checkout with the same configuration, as ``python train.py`` builds it (the RL
  Zoo's experiment manager, :func:`agents.train.experiment`): ``TetherReelResidualRandom-v1`` (the
  distribution-wide taper scaled by the action), the baseline's other env arguments
  (:func:`baseline_env_kwargs`: the privileged observation, a fifth of the episodes at the
  design point), the baseline's PPO hyperparameters (:func:`baseline_hyperparams`: this
  checkout's file tunes others, with 4 times the gradient steps per env step), with each number of sub-envs of
  ``--envs`` (batched, :class:`tether_env.sb3.TetherReelVecEnv`), the full flight, and then
  with the coarse tail of ``--tail-beads`` beads (:mod:`tether_env.tail`; 0 leaves it out);
- ``python train.py --algo ppo`` with no flag: its env (sensors only) with the
  hyperparameter file's envs, arguments and hyperparameters, at each bead count, and once
  at the file's own bead count (25), as the command runs it.

Beside them, the env alone (no PPO, the neutral action, one core, CPU time) in the
baseline's configuration there and here, with and without the tail.

A rollout holds the baseline's 1024 steps whatever the number of envs (``n_steps = 1024 /
envs``, at least 64). Each measurement reports the PPO hyperparameters its model was
built with; the run stops if those of the baseline and of this checkout's same
configuration differ in anything but ``n_steps``. The figure is env steps per second of
the whole ``learn`` call, after a warm-up rollout that compiles or loads the compiled code.

With ``--repeats R`` the PPO measurements are made R times, the baseline's and this
checkout's in turn each time, and each figure is the median of its R. The speed of a shared
machine drifts (here by up to two times within an hour), so the ratio is taken within each
repeat, of this checkout's configuration with the highest median over the baseline measured
just before it, and reported as the median of those R ratios, each listed beside it.
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from machine import machine

REPO = Path(__file__).resolve().parent.parent

DESCRIBE = """
def described(model):
    names = ("batch_size", "n_epochs", "gamma", "gae_lambda", "ent_coef", "vf_coef", "max_grad_norm",
             "normalize_advantage", "n_steps", "policy_kwargs")
    out = {name: repr(getattr(model, name)) for name in names}
    for name, schedule in (("learning_rate", model.lr_schedule), ("clip_range", model.clip_range)):
        out[name] = repr([float(schedule(progress)) for progress in (1.0, 0.5, 0.0)])  # as a schedule
    out["policy"] = str(model.policy)
    return out
"""
"""The PPO hyperparameters a measurement's model was built with, as text, to hold both sides to the same."""

TIMED_LEARN = """
import json, time
model.learn(total_timesteps=model.n_steps * model.n_envs)  # a warm-up rollout: compiles or loads the kernels
t0 = time.perf_counter()
model.learn(total_timesteps=steps, reset_num_timesteps=False)
print(json.dumps({"steps_per_s": steps / (time.perf_counter() - t0), "ppo": described(model)}))
"""
"""The timing both sides' measurements end with, once ``model`` and ``steps`` are set."""

BASELINE_MEASURE = """
import json, sys
import tether_env  # noqa: F401
from agents.train import algorithm_kwargs, load_hyperparams, make_vec_env
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize
env_id, overrides = sys.argv[1], json.loads(sys.argv[5])
n_beads, n_envs, steps = (int(a) for a in sys.argv[2:5])
params = load_hyperparams("ppo", env_id, {})
env_kwargs = dict(params["env_kwargs"], n_beads=n_beads, **overrides)
venv = VecNormalize(make_vec_env(env_id, env_kwargs, params["env_wrapper"], n_envs, 0), norm_reward=False)
kwargs = algorithm_kwargs(params)
kwargs["n_steps"] = max(64, 1024 // n_envs)
model = PPO(params["policy"], venv, seed=0, device="cpu", **kwargs)
"""
"""The measurement in the baseline's checkout: its own hyperparameter and env helpers."""

MEASURE = """
import json, sys, tempfile
from agents.train import experiment
env_id, overrides, ppo = sys.argv[1], json.loads(sys.argv[5]), json.loads(sys.argv[6])
n_beads, n_envs, steps = (int(a) for a in sys.argv[2:5])
if n_envs > 0:  # these envs and env arguments, the given PPO hyperparameters over the file's
    env_kwargs = {"n_beads": n_beads, **overrides}
    hyperparams = {**ppo, "n_envs": n_envs, "n_steps": max(64, 1024 // n_envs), "env_kwargs": env_kwargs}
elif n_beads > 0:  # the file's own envs, env arguments and hyperparameters, at this bead count
    params, _ = experiment("ppo", env_id, log_folder=tempfile.mkdtemp()).read_hyperparameters()
    hyperparams = {"env_kwargs": {**params.get("env_kwargs", {}), "n_beads": n_beads}}
else:  # the file as it is: python train.py --algo ppo
    hyperparams = {}
manager = experiment("ppo", env_id, log_folder=tempfile.mkdtemp(), hyperparams=hyperparams)
model, _ = manager.setup_experiment()
"""
"""The measurement here: the model and envs ``python train.py`` builds (the RL Zoo's experiment manager)."""

ENV_MEASURE = """
import json, os, sys, time
import gymnasium as gym
import numpy as np
import tether_env  # noqa: F401
env_id, kwargs, steps = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3])
os.sched_setaffinity(0, {max(os.sched_getaffinity(0))})  # one core
env = gym.make(env_id, **kwargs)
action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)  # the law as designed
def run(n):
    done = True
    for _ in range(n):
        if done:
            env.reset()
        _, _, terminated, truncated, _ = env.step(action)
        done = terminated or truncated
env.reset(seed=0)
run(300)
t0 = time.process_time()
run(steps)
print(json.dumps({"steps_per_s": steps / (time.process_time() - t0)}))
"""
"""The env alone, no PPO, on one core: CPU time of ``steps`` steps with the neutral action, new scenarios."""

BASELINE = ("TetherReelRandom-v0", {"action": "taper", "passive_law": "taper:distribution"})
"""The baseline's env id and its env arguments changed from its defaults (no spring switch)."""
OURS = "TetherReelResidualRandom-v1"
"""This checkout's env id for the baseline's configuration: the distribution-wide taper scaled by the action."""
SPRING_SWITCH = {"action", "passive_law", "taper_range"}
"""The baseline's env arguments that set its action (the spring switch), which :data:`OURS` replaces."""
DEFAULT: tuple[str, dict] = ("TetherReelResidualRandom-v1", {})
"""``python train.py --algo ppo`` with no flag: its env and the hyperparameter file's envs and arguments."""
NOT_PPO = {"n_timesteps", "policy", "n_envs", "normalize", "env_wrapper", "env_kwargs", "eval_env_kwargs"}
"""Keys of a hyperparameter file that are not PPO's arguments (both sides normalise observations
only and reward log J, so these agree in effect though they are spelled differently)."""


def _file_entry(checkout: Path, env_id: str) -> dict:
    import yaml

    return dict(yaml.safe_load((checkout / "agents/hyperparams/ppo.yml").read_text())[env_id])


def baseline_env_kwargs(baseline: Path) -> dict:
    """The baseline's default env arguments less its spring switch and bead count, for :data:`OURS`.

    At dc997bf: the privileged observation and ``design_point_fraction=0.2`` (a fifth of
    the resets fly the design point, whose no-brake flight each process flies once).
    """
    env_kwargs = _file_entry(baseline, BASELINE[0])["env_kwargs"]
    return {key: value for key, value in env_kwargs.items() if key not in SPRING_SWITCH | {"n_beads"}}


def baseline_hyperparams(baseline: Path) -> dict:
    """The baseline's PPO hyperparameters, as overrides of this checkout's file for :data:`OURS`.

    Each PPO key the baseline's file sets for its env, and for each key that only this
    checkout's file sets (``max_grad_norm``), PPO's own default, which the baseline flew.
    """
    from stable_baselines3 import PPO

    theirs, ours = _file_entry(baseline, BASELINE[0]), _file_entry(REPO, OURS)
    defaults = inspect.signature(PPO.__init__).parameters
    out = {key: value for key, value in theirs.items() if key not in NOT_PPO}
    out.update({key: defaults[key].default for key in ours.keys() - theirs.keys() - NOT_PPO})
    return out


def _run(checkout: Path, script: str, args: list[str]) -> dict:
    """The JSON line a script prints last, run in a fresh process importing ``checkout``'s package."""
    env = dict(os.environ, PYTHONPATH=str(checkout))
    out = subprocess.run(
        [sys.executable, "-c", script, *args], cwd=checkout, env=env, capture_output=True, text=True, check=False
    )
    if out.returncode != 0:
        raise RuntimeError(f"measurement in {checkout} failed:\n{out.stderr[-3000:]}")
    return dict(json.loads(out.stdout.strip().splitlines()[-1]))


def measure(checkout: Path, env_id: str, overrides: dict, n_beads: int, n_envs: int, steps: int,
            ppo: dict | None = None) -> dict:
    """Env steps per second of PPO's ``learn`` in a fresh process importing ``checkout``'s package.

    ``n_envs`` 0 takes the hyperparameter file's envs and its arguments, and ``n_beads`` 0
    its bead count too; ``ppo`` overrides the file's PPO hyperparameters (this checkout only).
    Returns ``{"steps_per_s": ..., "ppo": ...}``, the second the model's hyperparameters as text.
    """
    args = [env_id, str(n_beads), str(n_envs), str(steps), json.dumps(overrides), json.dumps(ppo or {})]
    return _run(checkout, DESCRIBE + (MEASURE if checkout == REPO else BASELINE_MEASURE) + TIMED_LEARN, args)


def measure_env(checkout: Path, env_id: str, kwargs: dict, steps: int) -> float:
    """Env steps per second of CPU time of ``checkout``'s env alone, with no PPO, on one core."""
    return float(_run(checkout, ENV_MEASURE, [env_id, json.dumps(kwargs), str(steps)])["steps_per_s"])


def same_hyperparams(baseline: dict, ours: dict) -> None:
    """Stop unless two measurements' models have the same PPO hyperparameters, ``n_steps`` aside."""
    differ = [key for key in baseline if key != "n_steps" and baseline[key] != ours[key]]
    if differ:
        raise SystemExit("the two sides' PPO hyperparameters differ in " + ", ".join(
            f"{key} ({baseline[key]} against {ours[key]})" for key in differ))


def unpack(commit: str, folder: Path) -> Path:
    """The tree of ``commit``, unpacked into ``folder``."""
    archive = folder / "baseline.tar"
    subprocess.run(["git", "archive", "--format=tar", "-o", str(archive), commit], cwd=REPO, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(folder / "tree", filter="data")
    return folder / "tree"


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="dc997bf", help="the commit to compare with")
    parser.add_argument("--beads", type=int, nargs="+", default=[100, 25], help="bead counts")
    parser.add_argument("--envs", type=int, nargs="+", default=[1, 4, 16], help="sub-envs of this checkout")
    parser.add_argument("--tail-beads", type=int, default=10, help="beads of the coarse tail (0: not measured)")
    parser.add_argument("--steps", type=int, default=8192, help="training steps per measurement")
    parser.add_argument("--repeats", type=int, default=1,
                        help="PPO measurements of each side, in turn (figures: medians; the ratio: of pairs)")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    out: dict = {"machine": machine(),
                 "baseline": args.baseline, "steps": args.steps, "beads": {}}
    with tempfile.TemporaryDirectory() as scratch:
        baseline = unpack(args.baseline, Path(scratch))
        ppo, config = baseline_hyperparams(baseline), baseline_env_kwargs(baseline)
        out["hyperparams"], out["env_kwargs"] = ppo, config
        for n_beads in args.beads:
            variants = {"": config}  # the full flight, then with the tail
            if args.tail_beads:
                variants["_tail"] = {**config, "tail_beads": args.tail_beads}
            repeats: dict[str, list[float]] = {}
            for _ in range(args.repeats):  # the baseline and this checkout in turn, each repeat
                first = measure(baseline, *BASELINE, n_beads, 1, args.steps)
                repeats.setdefault("baseline_1_env", []).append(first["steps_per_s"])
                for suffix, overrides in variants.items():
                    for n_envs in args.envs:
                        ours = measure(REPO, OURS, overrides, n_beads, n_envs, args.steps, ppo)
                        same_hyperparams(first["ppo"], ours["ppo"])
                        repeats.setdefault(f"ours_{n_envs}_envs{suffix}", []).append(ours["steps_per_s"])
            row: dict = {key: statistics.median(values) for key, values in repeats.items()}
            row["train_py_default"] = measure(REPO, *DEFAULT, n_beads, 0, args.steps)["steps_per_s"]
            theirs = {**_file_entry(baseline, BASELINE[0])["env_kwargs"], **BASELINE[1], "n_beads": n_beads}
            row["env_alone_baseline"] = measure_env(baseline, BASELINE[0], theirs, args.steps)
            for suffix, overrides in variants.items():
                row[f"env_alone{suffix}"] = measure_env(REPO, OURS, {**overrides, "n_beads": n_beads}, args.steps)
            best = max((k for k in repeats if k.startswith("ours")), key=lambda k: row[k])
            paired = [a / b for a, b in zip(repeats[best], repeats["baseline_1_env"], strict=True)]
            row["best"], row["best_ratio"] = best, statistics.median(paired)
            row["default_ratio"] = row["train_py_default"] / row["baseline_1_env"]
            if args.repeats > 1:
                row["repeats"], row["best_ratios"] = repeats, paired
            out["beads"][str(n_beads)] = row
            print(f"{n_beads} beads: " + ", ".join(f"{k} {v:.2f}" for k, v in row.items() if isinstance(v, float)),
                  flush=True)
            if args.repeats > 1:
                print(f"  {best} / baseline, each repeat: " + ", ".join(f"{r:.2f}" for r in paired), flush=True)
        # python train.py --algo ppo as it runs: the file's envs, bead count and hyperparameters
        out["train_py_no_flag"] = measure(REPO, *DEFAULT, 0, 0, args.steps)["steps_per_s"]
        print(f"train.py, no flag: {out['train_py_no_flag']:.2f}", flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
