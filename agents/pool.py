"""Independent tasks spread over processes: a local pool by default, a Ray cluster when given its address.

:func:`run_tasks` calls ``function(*args)`` for every ``args`` of a list and returns the
results in the list's order, whatever the scheduling; ``on_result(i, result)``, if given,
is called here as each task ends (to keep finished work of a long run that is cut off):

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
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any


def check_jobs(jobs: Any) -> int:
    """``jobs`` as an int, or a ``ValueError`` naming its range."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    return jobs


def run_tasks(function: Callable[..., Any], tasks: Sequence[Sequence[Any]], *, jobs: int = 2,
              address: str | None = None, on_result: Callable[[int, Any], None] | None = None) -> list[Any]:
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
    on_result : callable, optional
        Called here with a task's index and result as soon as it ends.
    """
    check_jobs(jobs)
    report = on_result if on_result is not None else (lambda i, result: None)
    if address is not None:
        return _run_on_ray(function, tasks, jobs, address, report)
    results: list[Any] = [None] * len(tasks)
    if jobs == 1 or len(tasks) <= 1:
        for i, args in enumerate(tasks):
            results[i] = function(*args)
            report(i, results[i])
        return results
    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        index = {pool.submit(function, *args): i for i, args in enumerate(tasks)}
        for future in as_completed(index):
            results[index[future]] = future.result()
            report(index[future], results[index[future]])
    return results


def _run_on_ray(function: Callable[..., Any], tasks: Sequence[Sequence[Any]], jobs: int, address: str,
                report: Callable[[int, Any], None]) -> list[Any]:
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
        refs = [remote.remote(*args) for args in tasks]
        index = {ref: i for i, ref in enumerate(refs)}
        results: list[Any] = [None] * len(tasks)
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            results[index[done[0]]] = ray.get(done[0])
            report(index[done[0]], results[index[done[0]]])
        return results
    finally:
        if started:
            ray.shutdown()
