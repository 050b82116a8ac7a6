"""Optuna search spaces of ``--optimize`` that the RL Zoo's lack.

The Zoo's PPO sampler (``rl_zoo3.hyperparams_opt.sample_ppo_params``) returns a whole
``policy_kwargs``, which replaces the hyperparameter file's: every trial then starts with
SB3's ``log_std_init = 0``, a spread of one on actions in [-1, 1]. On this package's envs
such noise is a brake slammed on and off every control interval (a rate limit that
jumps by 250 ft/s), so a study would rank hyperparameters by how they survive it. The
Zoo samples neither the initial spread nor state-dependent exploration (gSDE, SB3's
``use_sde``), which draws noise that varies smoothly with the state. How small the spread
must be was measured: the distribution-wide taper flown through the rate set-point on 20
validation scenarios, with Gaussian noise of spread 0, 0.005, 0.02, 0.05 and 0.2 added to
its actions, has mean J 0.29, 0.29, 0.52, 7.0 and 4.7e6 (25 beads). The initial
``log_std_init`` is drawn from [-5, -1] (spreads 0.007-0.37; the residual's hand-tuned
-1.5 inside). :func:`sample_ppo_params`
is the Zoo's space with those two added and the minibatch kept to at least 32 samples
and rollouts to at least 256 steps (an episode is 40-160 control steps), converted to
SB3's arguments by the Zoo's own ``convert_onpolicy_params``.

The discount and GAE's lambda decay per control step, so their ranges are set for the
env's control interval: ``1 - gamma`` in [1e-4, 0.03] and ``1 - lambda`` in [1e-4, 0.1] at
0.1 s (discount horizons of 3.3-1000 s), both times ``control_interval_s / 0.1``, so the
same horizons in seconds at any interval (a horizon is ``interval / (1 - gamma)``). At 5 ms
the 0.1 s ranges would give horizons of 0.17-50 s, 60 % of the draws under 5 s, in a
deployment of 5-20 s: a snatch at full length, thousands of steps after the force that
caused it, would not reach the value of the early steps.
"""

from __future__ import annotations

from typing import Any

REFERENCE_INTERVAL_S = 0.1
"""Control interval [s] at which the discount ranges are the module docstring's."""


def sample_ppo_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict,
                      control_interval_s: float = REFERENCE_INTERVAL_S) -> dict[str, Any]:
    """PPO hyperparameters for one Optuna ``trial`` (the Zoo's sampler signature; module docstring).

    ``control_interval_s`` [s] scales the ranges of ``1 - gamma`` and ``1 - lambda``.
    """
    from rl_zoo3.hyperparams_opt import convert_onpolicy_params

    per_step = control_interval_s / REFERENCE_INTERVAL_S
    sampled = {
        "batch_size_pow": trial.suggest_int("batch_size_pow", 5, 9),  # 32-512
        "n_steps_pow": trial.suggest_int("n_steps_pow", 8, 12),  # 256-4096
        "one_minus_gamma": trial.suggest_float("one_minus_gamma", 1e-4 * per_step, 0.03 * per_step, log=True),
        "one_minus_gae_lambda": trial.suggest_float("one_minus_gae_lambda", 1e-4 * per_step, 0.1 * per_step, log=True),
        "learning_rate": trial.suggest_float("learning_rate", 1e-5, 2e-3, log=True),
        "ent_coef": trial.suggest_float("ent_coef", 1e-8, 0.1, log=True),
        "clip_range": trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3, 0.4]),
        "n_epochs": trial.suggest_categorical("n_epochs", [1, 5, 10, 20]),
        "max_grad_norm": trial.suggest_float("max_grad_norm", 0.3, 2.0),
        "net_arch": trial.suggest_categorical("net_arch", ["tiny", "small", "medium"]),
        "activation_fn": trial.suggest_categorical("activation_fn", ["tanh", "relu"]),
    }
    log_std_init = trial.suggest_float("log_std_init", -5.0, -1.0)
    use_sde = trial.suggest_categorical("use_sde", [False, True])
    for name in ("n_steps", "batch_size"):
        trial.set_user_attr(name, 2 ** sampled[f"{name}_pow"])
    trial.set_user_attr("gamma", 1.0 - sampled["one_minus_gamma"])
    hyperparams = convert_onpolicy_params(sampled)
    hyperparams["policy_kwargs"]["log_std_init"] = log_std_init
    hyperparams["use_sde"] = use_sde
    if use_sde:
        hyperparams["sde_sample_freq"] = trial.suggest_categorical("sde_sample_freq", [-1, 8, 32])
    return hyperparams


SAMPLERS = {"ppo": sample_ppo_params}
"""This package's sampler of each algorithm that has one; the others are the Zoo's."""
