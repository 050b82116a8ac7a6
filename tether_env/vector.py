"""Many TetherReel envs stepped together: their physics in one compiled call, over the cores.

``gym.make_vec("TetherReelRandom-v1", num_envs=16)`` gives a :class:`TetherReelVectorEnv`
(every id registers it as its ``vector_entry_point``); ``tether_env.sb3.TetherReelVecEnv``
is the same batch as a Stable-Baselines3 ``VecEnv``. Gymnasium's ``SyncVectorEnv`` and
SB3's ``DummyVecEnv`` step their envs one after another, and ``AsyncVectorEnv`` and
``SubprocVecEnv`` pay a process and a pipe per env; here a step runs every sub-env's physics
in one call of :func:`tether_env.physics.integrate_many`, threads of the compiled kernel on
the machine's cores. That is what neither library has: Python-free parallel stepping of
many independent simulations.

Each sub-env is a plain :class:`~tether_env.env.TetherReelEnv`, stepped in the three parts
of its own :meth:`~tether_env.env.TetherReelEnv.step` (``begin_step``, the physics,
``end_step``), so its observations, rewards and metrics are those of the single env to the
last bit; tests hold them to ``SyncVectorEnv`` and ``DummyVecEnv`` on the same envs. The
single env stays the reference. Everything around the physics (autoreset, seeding, infos)
is the libraries' own: the batch classes subclass ``SyncVectorEnv`` and ``DummyVecEnv``
and only run the physics before their ``step``.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.vector.utils import iterate

from . import physics as dyn
from .env import TetherReelEnv
from .simulate import NOMINAL_CHUNK_S, SimulationDivergedError, advance_many, nominal_flight, nominal_impacts_ft
from .tail import fly_many, nominal_impacts_with_tail_ft, nominal_tail_flight


def step_many(envs: Sequence[TetherReelEnv], actions: Sequence[Any]) -> list[tuple]:
    """:meth:`TetherReelEnv.step` of each env with its action, the physics of all in one batch.

    As in the single env: the control interval up to the reel's lock, then, for the envs
    whose reel locked, the rest of the flight. The no-brake flight of each env's scenario
    (for the miss distance, :func:`~tether_env.simulate.nominal_impact_ft`) is flown
    :data:`~tether_env.simulate.NOMINAL_CHUNK_S` at a time beside the control intervals,
    so that its cost is spread over the episode's steps and the cores instead of falling
    on the last step; any rest is flown when the episode ends. With a coarse tail
    (``tail_beads``) the rests of the flights and the no-brake flights are
    :class:`~tether_env.tail.TailFlight` pieces, flown the same way. Returns each env's
    ``(observation, reward, terminated, truncated, info)``.
    """
    if len(envs) == 1:  # nothing to share the cores with: the single env's own step is the quickest
        return [envs[0].step(actions[0])]
    durations = [env.begin_step(action) for env, action in zip(envs, actions, strict=True)]
    sims = [env.deployment for env in envs]
    outcomes = advance_many(sims, durations, stop_at_lock=True)
    diverged = [isinstance(o, SimulationDivergedError) for o in outcomes]
    locked = [i for i, o in enumerate(outcomes) if not diverged[i] and o == dyn.STATUS_LOCKED]
    with_tail = [i for i in locked if envs[i].tail_beads is not None]
    locked = [i for i in locked if envs[i].tail_beads is None]
    rests = [envs[i].rest_with_tail() for i in with_tail]
    # the rest of the flight of each env whose reel locked, a piece of every no-brake flight and the first
    # piece of each rest with a coarse tail, together; then the rests' other pieces
    full = [env.scenario for env in envs if env.tail_beads is None]
    nominal = [f for f in dict.fromkeys(nominal_flight(s) for s in full) if f is not None]
    tailed = dict.fromkeys((env.scenario, env.tail_beads) for env in envs if env.tail_beads is not None)
    no_brake = [f for s, beads in tailed if (f := nominal_tail_flight(s, beads)) is not None]
    pieces = [(f, p) for f in rests + no_brake if (p := f.piece()) is not None]
    flights = [sims[i] for i in locked] + nominal + [p[0] for _, p in pieces]
    durations = [envs[i].flight_time_left_s for i in locked] + [NOMINAL_CHUNK_S] * len(nominal)
    durations += [p[1] for _, p in pieces]
    stops = [False] * (len(locked) + len(nominal)) + [p[2] for _, p in pieces]
    results = advance_many(flights, durations, stop_at_lock=stops)
    for i, outcome in zip(locked, results, strict=False):
        diverged[i] = isinstance(outcome, SimulationDivergedError)
    for (flight, _), outcome in zip(pieces, results[len(locked) + len(nominal):], strict=True):
        flight.advanced(outcome)
    fly_many(rests)
    for i, rest in zip(with_tail, rests, strict=True):
        diverged[i] = rest.error is not None
    ended = [i for i, (env, d) in enumerate(zip(envs, diverged, strict=True)) if not d and env.landed]
    nominal_impacts_ft([envs[i].scenario for i in ended if envs[i].tail_beads is None])
    nominal_impacts_with_tail_ft([(envs[i].scenario, beads) for i in ended if (beads := envs[i].tail_beads)])
    return [env.end_step(d) for env, d in zip(envs, diverged, strict=True)]


def check_num_envs(num_envs: Any) -> int:
    """``num_envs`` as an int, or a ``ValueError`` naming its range."""
    if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) or not 1 <= num_envs <= 4096:
        raise ValueError(f"num_envs must be an integer in [1, 4096], got {num_envs!r}")
    return int(num_envs)


class Prestepped(gym.Wrapper):
    """A sub-env of a batch: its next ``step`` returns the result the batch computed for it.

    With no result waiting it steps the env itself. This lets the vector envs of
    Gymnasium and SB3 do all their own bookkeeping (autoreset, infos, observation buffers)
    around a batch that has already run the physics, and lets wrappers that leave the
    action alone (a reward transform, a monitor) sit outside it. A wrapper that changed the
    action would reach a step already taken with another one: that is an error.
    """

    def __init__(self, env: TetherReelEnv) -> None:
        if not isinstance(env, TetherReelEnv):
            raise ValueError(f"env must be a TetherReelEnv, got {env!r}")
        super().__init__(env)
        self.result: tuple | None = None
        self.action: Any = None

    def step(self, action: Any) -> tuple:
        """The waiting result, or a step of the env."""
        result, self.result = self.result, None
        if result is None:
            return self.env.step(action)
        if not np.array_equal(np.asarray(action), np.asarray(self.action)):
            raise RuntimeError(
                "a wrapper changed the action after the batch had stepped this env with another: wrap a batched "
                "TetherReel env only in wrappers that leave the action alone"
            )
        return result


def batchable_env(**env_kwargs: Any) -> Prestepped:
    """A :class:`~tether_env.env.TetherReelEnv` with these arguments, ready to be stepped in a batch."""
    return Prestepped(TetherReelEnv(**env_kwargs))


def find_prestepped(env: gym.Env) -> Prestepped:
    """The :class:`Prestepped` layer of a wrapped env, or a ``ValueError``."""
    layer: Any = env
    while not isinstance(layer, Prestepped):
        if not hasattr(layer, "env"):
            raise ValueError(f"a batched sub-env must wrap tether_env.vector.batchable_env(...), got {env!r}")
        layer = layer.env
    return layer


def prestep(envs: Sequence[Prestepped], actions: Sequence[Any]) -> None:
    """Run :func:`step_many` for these sub-envs and leave each its result."""
    results = step_many([cast(TetherReelEnv, env.unwrapped) for env in envs], actions)
    for env, action, result in zip(envs, actions, results, strict=True):
        env.result, env.action = result, action


class TetherReelVectorEnv(SyncVectorEnv):
    """``num_envs`` TetherReel envs with the arguments ``env_kwargs``, stepped as one batch.

    Gymnasium's ``SyncVectorEnv`` in every respect (autoreset modes, seeding, infos,
    ``call``, ``get_attr``), with each step's physics run first for all sub-envs at once.
    ``reset(seed=s)`` seeds sub-env ``i`` with ``s + i``.
    """

    def __init__(
        self, num_envs: int = 1, *, autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP, **env_kwargs: Any
    ) -> None:
        n = check_num_envs(num_envs)
        super().__init__([functools.partial(batchable_env, **env_kwargs)] * n, autoreset_mode=autoreset_mode)

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-env (see ``SyncVectorEnv.step``), the physics of all in one batch."""
        rows = list(iterate(self.action_space, actions))
        if len(rows) != self.num_envs:
            raise ValueError(f"actions must have shape {self.action_space.shape}, got {np.shape(actions)}")
        resetting = self._autoreset_envs if self.autoreset_mode == AutoresetMode.NEXT_STEP else np.zeros(len(rows))
        stepping = [i for i in range(self.num_envs) if not resetting[i]]
        prestep([cast(Prestepped, self.envs[i]) for i in stepping], [rows[i] for i in stepping])
        return super().step(actions)
