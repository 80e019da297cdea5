"""The options that choose where a command's batches of jobs run, shared by the commands.

``add_executor_args(parser)`` adds::

    --executor {local,ray}   local process pool (default) or Ray tasks
    --address ADDR           Ray cluster to join (with --executor ray); default: a local instance
    --workers N, -w N        jobs run at once (default: every core, or every CPU of the cluster)
    --start-method M         how a local pool starts its workers: fork (default), spawn, forkserver

and ``executor_from_args(args)`` turns them into a :class:`compskill.parallel.JobExecutor` for
``map_jobs(..., executor=...)`` or :func:`compskill.parallel.use_executor`.
"""

from __future__ import annotations

import argparse

from compskill.parallel import EXECUTORS, JobExecutor, make_executor

__all__ = ["add_executor_args", "executor_from_args", "positive_int"]


def positive_int(text: str) -> int:
    """An argparse ``type``: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def add_executor_args(parser: argparse.ArgumentParser, *, workers_help: str | None = None) -> None:
    """Add ``--executor``, ``--address`` and ``--workers`` to ``parser``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser (or an argument group of it).
    workers_help : str, optional
        The help text of ``--workers``, if the command needs its own.
    """
    parser.add_argument(
        "--executor",
        choices=EXECUTORS,
        default="local",
        help="where the jobs run: a local process pool or Ray tasks (default: %(default)s)",
    )
    parser.add_argument(
        "--address",
        metavar="ADDR",
        default=None,
        help="Ray cluster to join, e.g. auto or ray://HOST:10001 (needs --executor ray; "
        "default: start a local Ray instance)",
    )
    parser.add_argument(
        "--workers",
        "-w",
        type=positive_int,
        default=None,
        metavar="N",
        help=workers_help or "jobs run at once (default: every core, or every CPU of the cluster)",
    )
    parser.add_argument(
        "--start-method",
        choices=("fork", "spawn", "forkserver"),
        default=None,
        help="how a local pool starts its workers (default: fork where the platform has it)",
    )


def executor_from_args(args: argparse.Namespace) -> JobExecutor:
    """The executor that the options of :func:`add_executor_args` describe.

    Ray is imported here when ``--executor ray`` is given, so that a missing installation is
    reported before any work starts; the Ray instance itself starts with the first batch.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with ``executor``, ``address`` and ``workers``.

    Returns
    -------
    JobExecutor
        A :class:`~compskill.parallel.LocalExecutor` or a ``RayExecutor``; close it (or use it
        as a context manager) when the command is done.

    Raises
    ------
    ValueError
        If ``--address`` is given with ``--executor local``.
    ImportError
        If ``--executor ray`` is given and Ray is not installed.
    """
    kind = getattr(args, "executor", "local")
    address = getattr(args, "address", None)
    workers = getattr(args, "workers", None)
    start_method = getattr(args, "start_method", None)
    if start_method is not None and kind != "local":
        raise ValueError(f"--start-method: local pools only, got --executor {kind}")
    if address is not None and kind != "ray":
        raise ValueError(
            f"--address: joins a Ray cluster and needs --executor ray, got --address {address} "
            f"with --executor {kind}"
        )
    if kind == "ray":
        from compskill._ray import import_ray

        import_ray()
    return make_executor(kind, workers=workers, address=address, start_method=start_method)
