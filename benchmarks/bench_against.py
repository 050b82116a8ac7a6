"""PPO training throughput of this checkout against an earlier commit, measured side by side in one run.

Run ``python benchmarks/bench_against.py [--baseline dc997bf] [--beads 100 25] [--envs 1 4 16]
[--steps 8192] [--json PATH]``. It unpacks the baseline commit (``git archive``) into a
scratch folder and, for each bead count, times PPO's ``learn`` (rollouts and gradient
updates, no evaluation callback) there and here in turn, each in a fresh process with its
own package on the path:

- the baseline at its default of one env: ``TetherReelRandom-v0`` with its default PPO
  hyperparameters and env arguments (``agents/hyperparams/ppo.yml`` of that commit), less
  its spring switch (``action="taper"``, ``passive_law="taper:distribution"``, which does
  not change the physics' cost);
- this checkout with the same configuration, as ``python train.py`` builds it (the RL
  Zoo's experiment manager, :func:`agents.train.experiment`): ``TetherReelResidualRandom-v1`` (the
  distribution-wide taper scaled by the action), the privileged observation, the same
  hyperparameters, with each number of sub-envs of ``--envs`` (batched,
  :class:`tether_env.sb3.TetherReelVecEnv`), the full flight, and then with the coarse
  tail of ``--tail-beads`` beads (:mod:`tether_env.tail`; 0 leaves it out);
- ``python train.py --algo ppo`` with no flag: its env (sensors only) with the
  hyperparameter file's envs and env arguments, at each bead count.

A rollout holds 1024 steps whatever the number of envs (``n_steps = 1024 / envs``, at least
64). The figure is env steps per second of the whole
``learn`` call, after a warm-up rollout that compiles or loads the compiled code.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from machine import machine

REPO = Path(__file__).resolve().parent.parent

BASELINE_MEASURE = """
import json, sys, time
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
model.learn(total_timesteps=kwargs["n_steps"] * n_envs)
t0 = time.perf_counter()
model.learn(total_timesteps=steps, reset_num_timesteps=False)
print(json.dumps({"steps_per_s": steps / (time.perf_counter() - t0)}))
"""
"""The measurement in the baseline's checkout: its own hyperparameter and env helpers."""

MEASURE = """
import json, sys, tempfile, time
from agents.train import experiment
env_id, overrides = sys.argv[1], json.loads(sys.argv[5])
n_beads, n_envs, steps = (int(a) for a in sys.argv[2:5])
if n_envs > 0:  # these envs and env arguments, the file's other hyperparameters
    env_kwargs = {"n_beads": n_beads, **overrides}
    hyperparams = {"n_envs": n_envs, "n_steps": max(64, 1024 // n_envs), "env_kwargs": env_kwargs}
else:  # the file's own envs and env arguments, at this bead count
    params, _ = experiment("ppo", env_id, log_folder=tempfile.mkdtemp()).read_hyperparameters()
    hyperparams = {"env_kwargs": {**params.get("env_kwargs", {}), "n_beads": n_beads}}
manager = experiment("ppo", env_id, log_folder=tempfile.mkdtemp(), hyperparams=hyperparams)
model, _ = manager.setup_experiment()
model.learn(total_timesteps=model.n_steps * model.n_envs)
t0 = time.perf_counter()
model.learn(total_timesteps=steps, reset_num_timesteps=False)
print(json.dumps({"steps_per_s": steps / (time.perf_counter() - t0)}))
"""
"""The measurement here: the model and envs ``python train.py`` builds (the RL Zoo's experiment manager)."""

BASELINE = ("TetherReelRandom-v0", {"action": "taper", "passive_law": "taper:distribution"})
"""The baseline's env id and its env arguments changed from its defaults (no spring switch)."""
OURS = ("TetherReelResidualRandom-v1", {"observation": "privileged"})
"""This checkout's env id with the baseline's configuration."""
DEFAULT = ("TetherReelResidualRandom-v1", {})
"""``python train.py --algo ppo`` with no flag: its env and the hyperparameter file's envs and arguments."""


def measure(checkout: Path, env_id: str, overrides: dict, n_beads: int, n_envs: int, steps: int) -> float:
    """Env steps per second of PPO's ``learn`` in a fresh process importing ``checkout``'s package."""
    env = dict(os.environ, PYTHONPATH=str(checkout))
    args = [env_id, str(n_beads), str(n_envs), str(steps), json.dumps(overrides)]
    script = MEASURE if checkout == REPO else BASELINE_MEASURE
    out = subprocess.run(
        [sys.executable, "-c", script, *args], cwd=checkout, env=env, capture_output=True, text=True, check=False
    )
    if out.returncode != 0:
        raise RuntimeError(f"measurement in {checkout} failed:\n{out.stderr[-3000:]}")
    return float(json.loads(out.stdout.strip().splitlines()[-1])["steps_per_s"])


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
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    out: dict = {"machine": machine(),
                 "baseline": args.baseline, "steps": args.steps, "beads": {}}
    with tempfile.TemporaryDirectory() as scratch:
        baseline = unpack(args.baseline, Path(scratch))
        for n_beads in args.beads:
            row = {"baseline_1_env": measure(baseline, *BASELINE, n_beads, 1, args.steps)}
            for n_envs in args.envs:
                row[f"ours_{n_envs}_envs"] = measure(REPO, *OURS, n_beads, n_envs, args.steps)
            row["train_py_default"] = measure(REPO, *DEFAULT, n_beads, 0, args.steps)
            for n_envs in args.envs if args.tail_beads else []:
                tail = {**OURS[1], "tail_beads": args.tail_beads}
                row[f"ours_{n_envs}_envs_tail"] = measure(REPO, OURS[0], tail, n_beads, n_envs, args.steps)
            row["best_ratio"] = max(v for k, v in row.items() if k.startswith("ours")) / row["baseline_1_env"]
            row["default_ratio"] = row["train_py_default"] / row["baseline_1_env"]
            out["beads"][str(n_beads)] = row
            print(f"{n_beads} beads: " + ", ".join(f"{k} {v:.2f}" for k, v in row.items()), flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
