"""Where a batched env step's time goes: the kernel's work, how well its rounds fill the cores, the rest.

Run ``python benchmarks/bench_schedule.py [--envs 64] [--beads 100] [--tail-beads 10]
[--steps 24576] [--json PATH]``. It steps ``tether_env.sb3.TetherReelVecEnv`` of
``TetherReelResidualRandom-v1`` (the neutral action: the distribution-wide taper; the
privileged observation and a fifth of the episodes at the design point, as
``bench_against.py`` trains it), a new scenario every episode, and wraps the two kernel
entry points that ``tether_env.simulate`` calls (``tether_env.physics.integrate_many`` for
a round of many runs, ``integrate`` for a round of one) to record each round's wall time
and each run's kernel steps and nodes in flight. From those it splits the time of an env
step into:

- **the kernel's work**: each run's steps times the cost of a step with its nodes in flight
  (those off the reel, the mean of the run's first and last step), on one core; the cost of
  a step, ``a + b * nodes``, is timed on one thread beforehand on locked lines of
  ``--tail-beads`` and ``--beads`` beads;
- **the modelled schedule**: the rounds as the threads take their runs, one at a time in
  the order handed over (``numba.parallel_chunksize(1)``), each to the first free thread;
  its efficiency is the work over the threads' time, 1 when the cores never wait;
- **the kernel rounds as measured** (wall time of the calls): above the modelled schedule
  by the threads' start-up and what two runs at once cost each other;
- **the rest of the step**: Python (the brake interface, observations, infos, the typed
  lists the calls take, SB3's bookkeeping).

Why a model: a round runs its runs inside one compiled call, where no Python can time
them. Profilers time that call as one.
"""

from __future__ import annotations

import argparse
import heapq
import json
import time
from pathlib import Path

import numba
import numpy as np
from machine import machine

ENV_ID = "TetherReelResidualRandom-v1"
ENV_KWARGS = {"observation": "privileged", "design_point_fraction": 0.2}
"""The configuration ``bench_against.py`` trains (dc997bf's env arguments less its spring switch)."""


def step_cost_s(beads: tuple[int, int], duration_s: float = 2.0) -> tuple[float, float]:
    """``(a, b)`` of the kernel's cost of one step [s], ``a + b * nodes`` in flight, from two locked lines.

    Each line is flown to the reel's lock, then timed over ``duration_s`` on one thread.
    """
    from tether_env import Deployment, Scenario
    from tether_env import physics as dyn

    costs = []
    for n_beads in beads:
        sim = Deployment(Scenario(n_beads=n_beads), "none")
        sim.advance(60.0, stop_at_lock=True)  # compiled or loaded, and every bead in flight
        steps = sim.sc[dyn.S_STEPS]
        t0 = time.perf_counter()
        sim.advance(duration_s)
        costs.append((time.perf_counter() - t0) / (sim.sc[dyn.S_STEPS] - steps))
    nodes = [n + 2 for n in beads]
    b = (costs[1] - costs[0]) / (nodes[1] - nodes[0])
    return costs[0] - b * nodes[0], b


def makespan(costs: list[float], threads: int) -> float:
    """Time [s] for ``threads`` to run ``costs`` taken one at a time in order, each by the first free thread."""
    free = [0.0] * threads
    for cost in costs:
        heapq.heappush(free, heapq.heappop(free) + cost)
    return max(free)


class Rounds:
    """While entered: the kernel rounds of ``tether_env.simulate``, their wall time and each run's steps and
    mean nodes in flight.

    ``overhead_s`` is the recording's own time, to leave out of the step's.
    """

    def __init__(self) -> None:
        from tether_env import physics as dyn

        self.dyn = dyn
        self.rounds: list[tuple[float, list[tuple[int, float]]]] = []
        self.overhead_s = 0.0

    def __enter__(self) -> Rounds:
        self._many, self._one = self.dyn.integrate_many, self.dyn.integrate
        self.dyn.integrate_many, self.dyn.integrate = self.many, self.one
        return self

    def __exit__(self, *exc: object) -> None:
        self.dyn.integrate_many, self.dyn.integrate = self._many, self._one

    def clear(self) -> None:
        self.rounds.clear()
        self.overhead_s = 0.0

    def _timed(self, kernel, pos, sc, args) -> object:
        start = time.perf_counter()
        before = [(int(s[self.dyn.S_STEPS]), int(s[self.dyn.S_FIRST])) for s in sc]
        t0 = time.perf_counter()
        out = kernel(*args)
        t1 = time.perf_counter()
        runs = [(int(s[self.dyn.S_STEPS]) - steps, p.shape[0] - 0.5 * (first + s[self.dyn.S_FIRST]))
                for p, s, (steps, first) in zip(pos, sc, before, strict=True)]
        self.rounds.append((t1 - t0, runs))
        self.overhead_s += (t0 - start) + (time.perf_counter() - t1)
        return out

    def many(self, *args):
        return self._timed(self._many, args[0], args[2], args)

    def one(self, *args):
        return self._timed(self._one, [args[0]], [args[2]], args)


def measure(n_envs: int, n_beads: int, tail_beads: int | None, steps: int, warmup: int) -> dict:
    """The split of an env step's time [ms], over ``steps`` env steps after ``warmup`` batch steps."""
    from tether_env.sb3 import TetherReelVecEnv

    a, b = step_cost_s((tail_beads or 10, n_beads))
    kwargs = {**ENV_KWARGS, "n_beads": n_beads, "tail_beads": tail_beads}
    venv = TetherReelVecEnv.from_id(ENV_ID, n_envs, **kwargs)
    venv.seed(0)
    venv.reset()
    action = np.zeros((n_envs, *venv.action_space.shape), dtype=venv.action_space.dtype)
    with Rounds() as recorder:
        for _ in range(warmup):
            venv.step(action)
        recorder.clear()
        t0 = time.perf_counter()
        for _ in range(steps // n_envs):
            venv.step(action)
        total = time.perf_counter() - t0 - recorder.overhead_s
    threads = numba.get_num_threads()
    env_steps = (steps // n_envs) * n_envs
    work = kernel = schedule = bound = 0.0
    runs = 0
    for wall, round_runs in recorder.rounds:
        costs = [n * (a + b * nodes) for n, nodes in round_runs]
        kernel += wall
        work += sum(costs)
        schedule += makespan(costs, threads)
        bound += max(sum(costs) / threads, max(costs, default=0.0))
        runs += len(costs)
    per_step = 1e3 / env_steps  # s in all -> ms per env step
    return {
        "envs": n_envs, "beads": n_beads, "tail_beads": tail_beads, "threads": threads, "env_steps": env_steps,
        "steps_per_s": env_steps / total, "step_cost_s": [a, b],
        "rounds_per_env_step": len(recorder.rounds) / env_steps, "runs_per_round": runs / max(1, len(recorder.rounds)),
        "ms_per_env_step": {
            "whole_step": total * per_step,
            "kernel_work_one_core": work * per_step,
            "kernel_schedule_modelled": schedule * per_step,
            "kernel_lower_bound": bound * per_step,
            "kernel_measured": kernel * per_step,
            "outside_kernel": (total - kernel) * per_step,
        },
        "schedule_efficiency": work / (threads * schedule) if schedule else float("nan"),
    }


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, nargs="+", default=[64], help="sub-envs")
    parser.add_argument("--beads", type=int, default=100, help="beads of the line")
    parser.add_argument("--tail-beads", type=int, default=10, help="beads of the coarse tail (0: the full flight)")
    parser.add_argument("--steps", type=int, default=24576, help="env steps timed, over all sub-envs")
    parser.add_argument("--warmup", type=int, default=200, help="batch steps before the timing")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    out = {"machine": machine(), "env_id": ENV_ID, "env_kwargs": ENV_KWARGS, "runs": []}
    for n_envs in args.envs:
        for tail in (args.tail_beads or None, None) if args.tail_beads else (None,):
            row = measure(n_envs, args.beads, tail, args.steps, args.warmup)
            out["runs"].append(row)
            parts = ", ".join(f"{k} {v:.3f}" for k, v in row["ms_per_env_step"].items())
            print(f"{n_envs} envs, {args.beads} beads, tail {tail}: {row['steps_per_s']:.0f} steps/s; ms per env step: "
                  f"{parts}; schedule efficiency {row['schedule_efficiency']:.3f}", flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
