"""The slew limit of :mod:`agents.slew` in the training loop: an SB3 vector env wrapper.

``--hyperparams "vec_env_wrapper:{'agents.slew_env.SlewLimitVecEnv': {'max_change': D}}"``
trains a model whose applied actions move at most ``D`` per control step; the RL Zoo applies
it to the training env and the evaluations' env alike, and every later flight of the model
keeps it (:func:`agents.slew.training_slew_limit`).
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from .slew import check_max_change, limit_change


class SlewLimitVecEnv(VecEnvWrapper):
    """A vector env whose applied actions move at most ``max_change`` per step from the last ones applied.

    Each sub-env's episode starts from its neutral action (its ``neutral_action``), so an
    episode flies as :class:`agents.slew.SlewLimitedPolicy` ``.starting_at`` that action flies it. It wraps
    the vector env, not each env (the RL Zoo's ``vec_env_wrapper``), because the batched env
    (:mod:`tether_env.sb3`) steps its physics with the actions it is given, before any
    wrapper of a sub-env could change them.

    Parameters
    ----------
    venv : VecEnv
        Vector env of ``TetherReel`` envs, their action a Box.
    max_change : float
        Largest change of any action component in one control step [action units], in (0, 2].
    """

    def __init__(self, venv: VecEnv, max_change: float) -> None:
        super().__init__(venv)
        self.max_change = check_max_change(max_change)
        self._neutral = np.asarray(venv.get_attr("neutral_action"), dtype=np.float32).reshape(venv.num_envs, -1)
        self._last = self._neutral.copy()

    def reset(self) -> VecEnvObs:
        """Reset every sub-env; their next actions are limited around the neutral action."""
        self._last = self._neutral.copy()
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        """Step with each action moved at most ``max_change`` from its sub-env's last one."""
        actions = np.asarray(actions, dtype=np.float32).reshape(self._last.shape)
        self._last = limit_change(actions, self._last, self.max_change)
        self.venv.step_async(self._last.copy())

    def step_wait(self) -> VecEnvStepReturn:
        """The sub-envs' step; one whose episode ended (and was reset by the vector env) starts again from neutral."""
        obs, rewards, dones, infos = self.venv.step_wait()
        self._last[dones] = self._neutral[dones]
        return obs, rewards, dones, infos
