"""Independent tasks spread over processes: a local pool by default, a Ray cluster when given its address.

:func:`run_tasks` calls ``function(*args)`` for every ``args`` of a list and returns the
results in the list's order, whatever the scheduling:

- ``address=None``: a local ``ProcessPoolExecutor`` of ``jobs`` workers, started with
  ``spawn`` (the compiled physics runs numba threads, which ``fork`` does not copy
  safely); ``jobs=1`` runs every task here, in order;
- ``address="local"``: a Ray instance started here with ``jobs`` CPUs (to try the Ray path
  on one machine);
- any other address (``"auto"``, ``"ray://head:10001"``): ``ray.init(address=...)`` joins
  that cluster, and each task is a ``ray.remote`` call with one CPU. Every node needs this
  package installed (``pip install -e ".[ray]"``); Ray is an optional extra.

The function must be importable by name (a module-level function), as both pickle it.
Why not Ray alone: it is a heavy dependency for a sweep that fits one machine, so the
standard library's pool is the default and Ray is used only where it is asked for.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any


def check_jobs(jobs: Any) -> int:
    """``jobs`` as an int, or a ``ValueError`` naming its range."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    return jobs


def run_tasks(function: Callable[..., Any], tasks: Sequence[Sequence[Any]], *, jobs: int = 2,
              address: str | None = None) -> list[Any]:
    """``[function(*args) for args in tasks]``, spread over processes (see the module docstring).

    Parameters
    ----------
    function : callable
        A module-level function.
    tasks : sequence of sequences
        The positional arguments of each call.
    jobs : int
        Local worker processes (or the CPUs of a Ray instance started here), >= 1.
    address : str, optional
        A Ray cluster's address, ``"local"`` to start one here; None: the local pool.
    """
    check_jobs(jobs)
    if address is not None:
        return _run_on_ray(function, tasks, jobs, address)
    if jobs == 1 or len(tasks) <= 1:
        return [function(*args) for args in tasks]
    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(function, *args) for args in tasks]
        return [f.result() for f in futures]


def _run_on_ray(function: Callable[..., Any], tasks: Sequence[Sequence[Any]], jobs: int, address: str) -> list[Any]:
    try:
        import ray
    except ImportError as err:
        raise ImportError('a Ray address needs Ray: pip install -e ".[ray]"') from err
    started = not ray.is_initialized()
    if started:
        if address == "local":
            ray.init(num_cpus=jobs, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(function)
        return list(ray.get([remote.remote(*args) for args in tasks]))
    finally:
        if started:
            ray.shutdown()
