"""The Ray backend of :func:`compskill.parallel.map_jobs`: jobs as Ray remote tasks.

Ray is an optional dependency (``pip install 'compskill[ray]'``); this module imports it only
when a batch runs, so that ``compskill.parallel`` works without it.

Every worker of the Ray instance or cluster must be able to import compskill and the module of
the job function: a local instance uses this interpreter and searches this process's
``sys.path``; a cluster needs compskill installed on every node (or a ``runtime_env`` given to
``ray.init`` before the first batch).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable
from typing import Any, TypeVar

from compskill._validation import check_int
from compskill.parallel import NO_SHARED, default_workers

__all__ = ["RayExecutor", "import_ray"]

R = TypeVar("R")

INSTALL_HINT = "pip install 'compskill[ray]'"

# Ray remote function wrapping _run_job, made on first use (Ray is imported lazily).
_REMOTE: dict[str, Any] = {}

# In each Ray worker: the last shared argument, by object id, so that the jobs of one batch
# that land on the same worker deserialise it once.
_WORKER_SHARED: dict[str, Any] = {}


def import_ray() -> Any:
    """Import and return the ``ray`` module.

    Raises
    ------
    ImportError
        If Ray is not installed; the message says which extra to install.
    """
    try:
        import ray
    except ImportError as exc:
        raise ImportError(
            f"executor='ray' needs the optional dependency Ray: {INSTALL_HINT}"
        ) from exc
    return ray


def _run_job(fn: Callable[..., Any], shared_box: list[Any] | None, job: Any) -> Any:
    """Body of every Ray task: ``fn(job)``, or ``fn(shared, job)`` with the stored shared value.

    ``shared_box`` holds the shared value's ``ObjectRef`` inside a list so that Ray passes the
    reference rather than the value; the worker fetches it once per batch.
    """
    if shared_box is None:
        return fn(job)
    import ray

    (ref,) = shared_box
    key = ref.hex()
    if key not in _WORKER_SHARED:
        _WORKER_SHARED.clear()
        _WORKER_SHARED[key] = ray.get(ref)
    return fn(_WORKER_SHARED[key], job)


def _remote(ray: Any) -> Any:
    remote = _REMOTE.get("run_job")
    if remote is None:
        remote = ray.remote(num_cpus=1)(_run_job)
        _REMOTE["run_job"] = remote
    return remote


class RayExecutor:
    """Jobs as Ray remote tasks, on a local Ray instance or on a cluster.

    Ray starts (or is joined) when the first batch runs: with ``address``, ``ray.init(address)``
    joins that cluster; without, a local instance with ``num_cpus=workers`` is started. If Ray
    is already initialised in this process (by the caller or an earlier executor), that
    instance is used as it is. :meth:`close` shuts down what this executor started; otherwise
    Ray shuts down when the interpreter exits.

    Parameters
    ----------
    workers : int, optional
        Jobs run at once (>= 1). ``None``: every usable core for a local instance, every CPU of
        the cluster otherwise. Each job is a task of one CPU.
    address : str, optional
        The cluster to join: ``"auto"``, ``"HOST:6379"`` or ``"ray://HOST:10001"``.

    Raises
    ------
    TypeError, ValueError
        If ``workers`` is not an integer >= 1 or ``None``, or ``address`` is not a non-empty
        string or ``None``.

    Notes
    -----
    The job function must be a picklable, module-level function that the workers can import.
    A ``shared`` argument is stored once with ``ray.put``; each worker keeps the last one it
    fetched, so the jobs of a batch deserialise it once per worker.
    """

    kind: str = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        if workers is not None:
            check_int(workers, "workers", low=1)
        if address is not None and not isinstance(address, str):
            raise TypeError(
                f"address: expected a str such as 'auto' or 'ray://HOST:10001', got {address!r}"
            )
        if address is not None and not address.strip():
            raise ValueError(f"address: expected a non-empty str, got {address!r}")
        self.workers = workers
        self.address = address
        self._started = False  # whether this executor called ray.init
        self._local = False  # whether that call started a local instance

    def __repr__(self) -> str:
        return f"RayExecutor(workers={self.workers!r}, address={self.address!r})"

    def start(self) -> None:
        """Join the cluster or start the local instance now, unless Ray is already initialised.

        Raises
        ------
        ImportError
            If Ray is not installed.
        """
        ray = import_ray()
        if ray.is_initialized():
            return
        if self.address is not None:
            ray.init(address=self.address)
        else:
            n_cpus = default_workers() if self.workers is None else self.workers
            # The workers search this process's sys.path, as a forked local pool would, so that
            # job functions of modules that are importable here but not installed (a script's
            # directory, a test module) import there too.
            paths = [p for p in sys.path if p and os.path.isdir(p)]
            job_config = ray.job_config.JobConfig(code_search_path=paths)
            ray.init(num_cpus=n_cpus, include_dashboard=False, job_config=job_config)
            self._local = True
        self._started = True

    def map(
        self,
        fn: Callable[..., R],
        jobs: Iterable[Any],
        *,
        progress: Callable[[int, R], Any] | None = None,
        shared: Any = NO_SHARED,
    ) -> list[R]:
        """Run ``fn`` on every job as a Ray task and return the results in job order.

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
            An argument common to every job, stored once in Ray's object store.

        Returns
        -------
        list
            ``[fn(job) for job in jobs]`` (or ``fn(shared, job)``), in job order.

        Raises
        ------
        ImportError
            If Ray is not installed.
        Exception
            The first exception raised by a job (Ray's error is also an instance of the job's
            exception class); the jobs not yet submitted are dropped, those in flight are let
            finish.
        """
        jobs = list(jobs)
        if not jobs:
            return []
        ray = import_ray()
        self.start()
        remote = _remote(ray)
        shared_box = None if shared is NO_SHARED else [ray.put(shared)]
        if self.workers is not None:
            limit = self.workers
        else:
            limit = max(1, int(ray.cluster_resources().get("CPU", 1)))
        if self._local:
            # The local instance runs at most num_cpus tasks at once; queue more so that a worker
            # never waits for the driver to submit its next job (measured on 2 CPUs: 4x cuts the
            # overhead per trivial job by about a third against 2x).
            limit *= 4
        results: list[Any] = [None] * len(jobs)
        pending: dict[Any, int] = {}
        next_job = 0

        def submit_until_full() -> None:
            nonlocal next_job
            while next_job < len(jobs) and len(pending) < limit:
                pending[remote.remote(fn, shared_box, jobs[next_job])] = next_job
                next_job += 1

        submit_until_full()
        try:
            while pending:
                refs = list(pending)
                # Block for one result, then take every other one already done without waiting.
                done, rest = ray.wait(refs, num_returns=1)
                if rest:
                    done += ray.wait(rest, num_returns=len(rest), timeout=0)[0]
                for ref, value in zip(done, ray.get(done), strict=True):
                    i = pending.pop(ref)
                    results[i] = value
                    if progress is not None:
                        progress(i, value)
                submit_until_full()
        except BaseException:
            # Let the few tasks in flight finish instead of cancelling them: with Ray 2.60 a
            # cancel racing a task's completion aborted the driver ("Tried to complete task that
            # was not pending"), seen once in this test suite. Jobs not yet submitted never are.
            if pending:
                ray.wait(list(pending), num_returns=len(pending))
            raise
        return results

    def close(self) -> None:
        """Shut down the local Ray instance, or leave the cluster, if this executor started it."""
        if not self._started:
            return
        ray = import_ray()
        if ray.is_initialized():
            ray.shutdown()
        self._started = False
        self._local = False

    def with_workers(self, workers: int | None) -> RayExecutor:
        """A new executor with another number of workers and the same address."""
        return RayExecutor(workers, self.address)

    def __enter__(self) -> RayExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
