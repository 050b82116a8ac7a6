"""A ``"taper_spring"`` PPO agent grown into the ``"taper_spring_select"`` mode, to train on with ``-i``.

``python scripts/grow_select_head.py [--policy models/ppo_base.zip] [--select-bias -0.5] --out DIR``
writes ``DIR/grown.zip`` and ``DIR/grown.vecnormalize.pkl`` (with ``DIR/grown.config.json``):
the same network and statistics, with

- one more input, the select mode's last observation (spring chosen, 0 or 1), whose weights
  start at zero and whose normalisation statistics start at mean 0, variance 1;
- one more output, ``a[2]`` (the choice at release), whose weights start at zero, bias at
  ``--select-bias`` and log standard deviation at ``--select-log-std``;
- optionally (``--taper-log-std``) a new log standard deviation of ``a[0]`` and ``a[1]``:
  a small one makes the taper branch fly almost as the deterministic agent, so that the
  choice at release is judged against that branch, not against its exploration noise.

So the grown policy flies every episode as the trained agent does, except that it chooses
the held ``a = (1, 1)`` with the probability the bias gives. Train on with
``python train.py --algo ppo -i DIR/grown.zip --env-kwargs action:taper_spring_select``.
"""

from __future__ import annotations

import argparse
import copy
import json
import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import tether_env  # noqa: F401  (registers the envs)


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", type=Path, default=Path("models/ppo_base.zip"), help="a taper_spring PPO model")
    parser.add_argument("--select-bias", type=float, default=-0.5, help="starting mean of a[2]")
    parser.add_argument("--select-log-std", type=float, default=-1.5, help="starting log standard deviation of a[2]")
    parser.add_argument("--taper-log-std", type=float, default=None,
                        help="log standard deviation of a[0] and a[1] (default: the model's)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the grown model")
    args = parser.parse_args()
    config = json.loads(args.policy.with_name(args.policy.stem + ".config.json").read_text())
    if config["env_kwargs"].get("action") != "taper_spring" or config["algo"] != "ppo":
        raise SystemExit(f"--policy must be a PPO model in the taper_spring mode: {args.policy}")
    old = PPO.load(str(args.policy), device="cpu")
    env_kwargs = {**config["env_kwargs"], "action": "taper_spring_select"}
    venv = DummyVecEnv([lambda: gym.make(config["env"], **env_kwargs)])
    hyper = config["hyperparams"]
    grown = PPO("MlpPolicy", venv, seed=config["seed"], policy_kwargs=hyper["policy_kwargs"], device="cpu")
    new_state = grown.policy.state_dict()
    for name, value in old.policy.state_dict().items():
        target = new_state[name]
        if value.shape == target.shape:
            target.copy_(value)
        elif name in ("mlp_extractor.policy_net.0.weight", "mlp_extractor.value_net.0.weight"):
            target.zero_()
            target[:, : value.shape[1]] = value  # the new input column stays at zero
        elif name == "action_net.weight":
            target.zero_()
            target[: value.shape[0]] = value
        elif name == "action_net.bias":
            target[: value.shape[0]] = value
            target[value.shape[0]:] = args.select_bias
        elif name == "log_std":
            target[: value.shape[0]] = value if args.taper_log_std is None else args.taper_log_std
            target[value.shape[0]:] = args.select_log_std
        else:
            raise SystemExit(f"cannot grow {name}: {tuple(value.shape)} -> {tuple(target.shape)}")
    grown.policy.load_state_dict(new_state)
    with args.policy.with_name(args.policy.stem + ".vecnormalize.pkl").open("rb") as f:
        stats = pickle.load(f)  # the normalisation statistics, made one entry longer below
    norm = VecNormalize(venv, norm_reward=stats.norm_reward, clip_obs=stats.clip_obs, epsilon=stats.epsilon)
    norm.obs_rms = copy.deepcopy(stats.obs_rms)
    norm.obs_rms.mean = np.append(stats.obs_rms.mean, 0.0)
    norm.obs_rms.var = np.append(stats.obs_rms.var, 1.0)
    args.out.mkdir(parents=True, exist_ok=True)
    grown.save(str(args.out / "grown.zip"))
    norm.save(str(args.out / "grown.vecnormalize.pkl"))
    grown_config = {**config, "env_kwargs": env_kwargs, "grown_from": str(args.policy),
                    "select_bias": args.select_bias, "select_log_std": args.select_log_std,
                    "taper_log_std": args.taper_log_std}
    (args.out / "grown.config.json").write_text(json.dumps(grown_config, indent=2) + "\n")
    print(f"wrote {args.out / 'grown.zip'} and its statistics")


if __name__ == "__main__":
    main()
