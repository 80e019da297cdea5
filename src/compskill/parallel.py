"""Batches of independent jobs (trials, recordings, evaluations) on a pool of workers.

``map_jobs(fn, jobs, workers=...)`` returns ``[fn(job) for job in jobs]`` in job order. Every job
carries its own seed, so results do not depend on the number of workers or on which worker ran
which job. ``workers=1`` runs in the calling process (no pickling, easiest to debug); more
workers use a local process pool.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, TypeVar

from compskill._validation import check_int

__all__ = ["chunk", "default_workers", "map_jobs"]

J = TypeVar("J")
R = TypeVar("R")


def default_workers() -> int:
    """The number of usable CPU cores (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def map_jobs(
    fn: Callable[[J], R],
    jobs: Iterable[J],
    *,
    workers: int | None = None,
    progress: Callable[[int, R], Any] | None = None,
) -> list[R]:
    """Run ``fn`` on every job and return the results in job order.

    Parameters
    ----------
    fn : callable
        A picklable (module-level) function of one job.
    jobs : iterable
        The jobs; each should carry its own seed.
    workers : int, optional
        Number of worker processes; ``None`` uses :func:`default_workers`, 1 runs in-process.
    progress : callable, optional
        Called as ``progress(index, result)`` as each job finishes (in completion order).

    Raises
    ------
    ValueError
        If ``workers`` < 1.
    """
    jobs = list(jobs)
    n_workers = default_workers() if workers is None else check_int(workers, "workers", low=1)
    n_workers = min(n_workers, max(1, len(jobs)))
    results: list[Any] = [None] * len(jobs)
    if n_workers == 1:
        for i, job in enumerate(jobs):
            results[i] = fn(job)
            if progress is not None:
                progress(i, results[i])
        return results
    # "fork" starts workers fast and is safe here: no thread pools or GL contexts are held by
    # the parent when a batch starts. Fall back to the platform default elsewhere.
    method = "fork" if "fork" in mp.get_all_start_methods() else None
    ctx = mp.get_context(method)
    with ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx) as pool:
        futures = {pool.submit(fn, job): i for i, job in enumerate(jobs)}
        from concurrent.futures import as_completed

        for fut in as_completed(futures):
            i = futures[fut]
            results[i] = fut.result()
            if progress is not None:
                progress(i, results[i])
    return results


def chunk(seq: Sequence[J], size: int) -> list[Sequence[J]]:
    """Split ``seq`` into consecutive chunks of at most ``size`` items."""
    size = check_int(size, "size", low=1)
    return [seq[i : i + size] for i in range(0, len(seq), size)]
