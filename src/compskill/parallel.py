"""Batches of independent jobs (trials, recordings, evaluations) on a pool of workers.

``map_jobs(fn, jobs, workers=...)`` returns ``[fn(job) for job in jobs]`` in job order. Every job
carries its own seed, so results do not depend on the number of workers, on the backend or on
which worker ran which job.

Two backends share one interface, :class:`JobExecutor`:

* :class:`LocalExecutor` (the default): ``workers=1`` runs in the calling process (no pickling,
  easiest to debug); more workers use a local process pool.
* :class:`~compskill._ray.RayExecutor`: Ray remote tasks, on a local Ray instance or on a cluster
  that it joins by address (the optional extra ``pip install 'compskill[ray]'``).

``fn`` must be a picklable, module-level function (a lambda or a closure cannot be sent to a
worker process). With ``shared=payload`` the call is ``fn(payload, job)`` and the payload goes to
each worker once rather than once per job: the local pool hands it to its workers when they start
(inherited through ``fork`` where available), Ray stores it once with ``ray.put``.

A batch picks its executor in this order: the ``executor`` argument of :func:`map_jobs`, then the
one made current by :func:`use_executor` (so that a command can send the batches of a library
function that only takes ``workers`` to Ray), then a :class:`LocalExecutor` with ``workers``.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import multiprocessing as mp
import os
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TYPE_CHECKING, Any, Protocol, TypeVar, runtime_checkable

from compskill._validation import check_choice, check_int

if TYPE_CHECKING:  # at run time, loaded on first use by __getattr__ below
    from compskill._ray import RayExecutor

__all__ = [
    "EXECUTORS",
    "NO_SHARED",
    "JobExecutor",
    "LocalExecutor",
    "RayExecutor",
    "chunk",
    "current_executor",
    "default_workers",
    "make_executor",
    "map_jobs",
    "use_executor",
]

J = TypeVar("J")
R = TypeVar("R")

#: The names accepted by :func:`make_executor` and ``--executor``.
EXECUTORS: tuple[str, ...] = ("local", "ray")


class _NoShared:
    """The type of :data:`NO_SHARED`."""

    _instance: _NoShared | None = None

    def __new__(cls) -> _NoShared:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "NO_SHARED"

    def __reduce__(self) -> str:
        return "NO_SHARED"


#: Default of ``shared``: call ``fn(job)`` rather than ``fn(shared, job)``.
NO_SHARED: Any = _NoShared()

_CURRENT: contextvars.ContextVar[JobExecutor | None] = contextvars.ContextVar(
    "compskill_executor", default=None
)


def default_workers() -> int:
    """The number of usable CPU cores (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@runtime_checkable
class JobExecutor(Protocol):
    """What runs a batch of independent jobs: :class:`LocalExecutor` or ``RayExecutor``.

    ``workers`` is the number of jobs run at once (``None``: every core, or every CPU of the Ray
    cluster). ``map`` returns the results in job order and calls ``progress(index, result)`` as
    each job finishes; ``close`` releases what the executor started (a Ray instance). Executors
    are context managers that close on exit.
    """

    kind: str
    workers: int | None

    def map(
        self,
        fn: Callable[..., R],
        jobs: Iterable[Any],
        *,
        progress: Callable[[int, R], Any] | None = None,
        shared: Any = NO_SHARED,
    ) -> list[R]:
        """Run ``fn`` on every job; results in job order."""
        ...

    def close(self) -> None:
        """Release the executor's resources."""
        ...

    def with_workers(self, workers: int | None) -> JobExecutor:
        """A copy on the same backend with another number of workers."""
        ...


# Set in each worker process of a LocalExecutor pool by its initializer.
_WORKER_SHARED: Any = NO_SHARED


#: Seconds between a pool worker's checks that the process that started it is alive.
ORPHAN_CHECK_S = 0.5


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _exit_when_orphaned(parent: int, pool: int) -> None:
    # A worker whose pool's process was killed (kill -9 leaves no chance to shut the pool
    # down) would wait on its pipe for good; it ends itself instead. Its parent is the pool's
    # process (fork, spawn) or the forkserver, which outlives the pool's process.
    while True:
        time.sleep(ORPHAN_CHECK_S)
        if os.getppid() != parent or not _alive(pool):
            os._exit(1)


def _init_worker(shared: Any, threads: int | None, pool: int | None = None) -> None:
    """Initializer of each LocalExecutor pool worker: the shared argument, BLAS/OpenMP threads,
    and a watchdog thread that ends the worker when ``pool`` (the pid of the pool's process)
    or the worker's parent is gone."""
    global _WORKER_SHARED
    _WORKER_SHARED = shared
    if pool is not None:
        watch = (os.getppid(), pool)
        threading.Thread(target=_exit_when_orphaned, args=watch, daemon=True).start()
    if threads is not None:
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=threads)


def _call_with_worker_shared(fn: Callable[[Any, Any], R], job: Any) -> R:
    return fn(_WORKER_SHARED, job)


def _thread_limits(threads: int | None) -> contextlib.AbstractContextManager[Any]:
    if threads is None:
        return contextlib.nullcontext()
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=threads)


@dataclasses.dataclass(frozen=True)
class LocalExecutor:
    """Jobs on this machine: in this process (``workers=1``) or in a process pool.

    Parameters
    ----------
    workers : int, optional
        Number of worker processes (>= 1); ``None`` uses :func:`default_workers`. A batch never
        starts more processes than it has jobs.
    threads_per_worker : int or None, default 1
        BLAS and OpenMP threads of each job (set with threadpoolctl in each pool worker, and
        around the batch in-process), so that the workers do not oversubscribe the cores and
        every job computes with the same thread count on every backend (Ray's one-CPU tasks run
        one thread too); ``None`` keeps the libraries' defaults.
    start_method : {"fork", "spawn", "forkserver"}, optional
        How the pool starts its workers (:mod:`multiprocessing`); ``None``: ``"fork"`` where
        the platform has it, else the platform's default. Spawned workers import what they run
        afresh, so a task reaches them only by name or ``module:attr``
        (:func:`compskill.learning.tasks.get_task`), never by registration in the parent.

    Raises
    ------
    TypeError, ValueError
        If ``workers`` or ``threads_per_worker`` is not an integer >= 1 or ``None``, or
        ``start_method`` is not one this platform has.
    """

    workers: int | None = None
    threads_per_worker: int | None = 1
    start_method: str | None = None
    kind: str = dataclasses.field(default="local", init=False, repr=False)

    def __post_init__(self) -> None:
        if self.workers is not None:
            check_int(self.workers, "workers", low=1)
        if self.threads_per_worker is not None:
            check_int(self.threads_per_worker, "threads_per_worker", low=1)
        if self.start_method is not None:
            check_choice(self.start_method, "start_method", tuple(mp.get_all_start_methods()))

    def map(
        self,
        fn: Callable[..., R],
        jobs: Iterable[Any],
        *,
        progress: Callable[[int, R], Any] | None = None,
        shared: Any = NO_SHARED,
    ) -> list[R]:
        """Run ``fn`` on every job and return the results in job order.

        Parameters
        ----------
        fn : callable
            A picklable (module-level) function: ``fn(job)``, or ``fn(shared, job)`` when
            ``shared`` is given.
        jobs : iterable
            The jobs; each should carry its own seed.
        progress : callable, optional
            Called as ``progress(index, result)`` as each job finishes (in completion order).
        shared : object, optional
            An argument common to every job, sent to each worker process once.

        Returns
        -------
        list
            ``[fn(job) for job in jobs]`` (or ``fn(shared, job)``), in job order.
        """
        jobs = list(jobs)
        n_workers = default_workers() if self.workers is None else self.workers
        n_workers = min(n_workers, max(1, len(jobs)))
        has_shared = shared is not NO_SHARED
        results: list[Any] = [None] * len(jobs)
        if n_workers == 1:
            with _thread_limits(self.threads_per_worker):
                for i, job in enumerate(jobs):
                    results[i] = fn(shared, job) if has_shared else fn(job)
                    if progress is not None:
                        progress(i, results[i])
            return results
        # "fork" starts workers fast and passes ``shared`` without pickling it; it is safe here:
        # no thread pools or GL contexts are held by the parent when a batch starts. Fall back
        # to the platform default elsewhere.
        method = self.start_method
        if method is None and "fork" in mp.get_all_start_methods():
            method = "fork"
        pool = ProcessPoolExecutor(
            max_workers=n_workers,
            mp_context=mp.get_context(method),
            initializer=_init_worker,
            initargs=(shared, self.threads_per_worker, os.getpid()),
        )
        try:
            if has_shared:
                futures = {
                    pool.submit(_call_with_worker_shared, fn, job): i for i, job in enumerate(jobs)
                }
            else:
                futures = {pool.submit(fn, job): i for i, job in enumerate(jobs)}
            for fut in as_completed(futures):
                i = futures[fut]
                results[i] = fut.result()
                if progress is not None:
                    progress(i, results[i])
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
        return results

    def close(self) -> None:
        """Nothing to release: each batch's pool is shut down when the batch ends."""

    def with_workers(self, workers: int | None) -> LocalExecutor:
        """A copy with another number of workers."""
        return dataclasses.replace(self, workers=workers)

    def __enter__(self) -> LocalExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_executor(
    kind: str = "local",
    workers: int | None = None,
    address: str | None = None,
    start_method: str | None = None,
) -> JobExecutor:
    """An executor by name.

    Parameters
    ----------
    kind : {"local", "ray"}, default "local"
        The backend.
    workers : int, optional
        Jobs run at once (>= 1). ``None``: every usable core (local, and a local Ray instance),
        or every CPU of the Ray cluster joined by ``address``.
    address : str, optional
        Ray only: the cluster to join (``"auto"``, ``"HOST:6379"`` or ``"ray://HOST:10001"``);
        ``None`` starts a local Ray instance when the first batch runs.
    start_method : {"fork", "spawn", "forkserver"}, optional
        Local only: how the pool starts its workers (:class:`LocalExecutor`).

    Returns
    -------
    JobExecutor

    Raises
    ------
    ValueError
        If ``kind`` is unknown, ``workers`` < 1, or ``address`` is given with ``kind="local"``.
    TypeError
        If ``workers`` is not an integer or ``address`` not a string.
    """
    check_choice(kind, "executor", EXECUTORS)
    if kind == "local":
        if address is not None:
            raise ValueError(
                f"address: joins a Ray cluster and needs executor='ray', got address={address!r} "
                "with executor='local'"
            )
        return LocalExecutor(workers, start_method=start_method)
    if start_method is not None:
        raise ValueError(
            f"start_method: chooses how a local pool starts and needs executor='local', got "
            f"start_method={start_method!r} with executor={kind!r}"
        )
    from compskill._ray import RayExecutor

    return RayExecutor(workers, address)


def current_executor() -> JobExecutor | None:
    """The executor made current by :func:`use_executor`, or ``None``."""
    return _CURRENT.get()


@contextlib.contextmanager
def use_executor(executor: JobExecutor | None) -> Iterator[JobExecutor | None]:
    """Run the batches of :func:`map_jobs` inside the ``with`` block on ``executor``.

    Only calls of :func:`map_jobs` without an ``executor`` argument are affected; ``None``
    restores the default (a local pool). The setting is a context variable, so it is local to
    the thread (and asyncio task) that entered the block. It does not close ``executor``.

    Raises
    ------
    TypeError
        If ``executor`` is not a :class:`JobExecutor` or ``None``.
    """
    if executor is not None and not isinstance(executor, JobExecutor):
        raise TypeError(f"executor: expected a JobExecutor or None, got {executor!r}")
    token = _CURRENT.set(executor)
    try:
        yield executor
    finally:
        _CURRENT.reset(token)


def _resolve(
    executor: str | JobExecutor | None, workers: int | None, address: str | None
) -> JobExecutor:
    if isinstance(executor, str):
        return make_executor(executor, workers, address)
    if executor is not None and not isinstance(executor, JobExecutor):
        raise TypeError(
            f"executor: expected 'local', 'ray', a JobExecutor or None, got {executor!r}"
        )
    if address is not None:
        raise ValueError(
            f"address: only with executor='ray', got address={address!r} and executor={executor!r}"
        )
    chosen = executor if executor is not None else _CURRENT.get()
    if chosen is None:
        return LocalExecutor(workers)
    # An explicit worker count overrides the executor's own, on the same backend.
    return chosen if workers is None else chosen.with_workers(workers)


def map_jobs(
    fn: Callable[..., R],
    jobs: Iterable[Any],
    *,
    workers: int | None = None,
    progress: Callable[[int, R], Any] | None = None,
    executor: str | JobExecutor | None = None,
    address: str | None = None,
    shared: Any = NO_SHARED,
) -> list[R]:
    """Run ``fn`` on every job and return the results in job order.

    Parameters
    ----------
    fn : callable
        A picklable (module-level) function: ``fn(job)``, or ``fn(shared, job)`` when ``shared``
        is given.
    jobs : iterable
        The jobs; each should carry its own seed, so that the results depend neither on the
        number of workers nor on the backend.
    workers : int, optional
        Jobs run at once; 1 runs in-process with the local backend. ``None`` uses the
        executor's own count (every usable core by default). Given with an executor (an object,
        or the one made current by :func:`use_executor`), it overrides that executor's count
        for this batch; a local Ray instance keeps the CPUs it started with.
    progress : callable, optional
        Called as ``progress(index, result)`` as each job finishes (in completion order).
    executor : {"local", "ray"} or JobExecutor, optional
        The backend, by name (made with ``workers`` and ``address``) or as an object; ``None``
        uses the one made current by :func:`use_executor`, else a local pool.
    address : str, optional
        With ``executor="ray"``: the Ray cluster to join (see :func:`make_executor`).
    shared : object, optional
        An argument common to every job (e.g. a skill's payload), sent to each worker once.

    Returns
    -------
    list
        ``[fn(job) for job in jobs]`` (or ``fn(shared, job)``), in job order.

    Raises
    ------
    ValueError
        If ``workers`` < 1, ``executor`` is an unknown name, or ``address`` is given without
        ``executor="ray"``.
    TypeError
        If ``executor`` is neither a name nor a :class:`JobExecutor`.
    ImportError
        If the Ray backend is asked for and Ray is not installed (``pip install
        'compskill[ray]'``).
    """
    if workers is not None:
        check_int(workers, "workers", low=1)
    return _resolve(executor, workers, address).map(fn, jobs, progress=progress, shared=shared)


def __getattr__(name: str) -> Any:
    # RayExecutor lives in compskill._ray, which imports this module; load it on first use.
    if name == "RayExecutor":
        from compskill._ray import RayExecutor

        return RayExecutor
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def chunk(seq: Sequence[J], size: int) -> list[Sequence[J]]:
    """Split ``seq`` into consecutive chunks of at most ``size`` items."""
    size = check_int(size, "size", low=1)
    return [seq[i : i + size] for i in range(0, len(seq), size)]
