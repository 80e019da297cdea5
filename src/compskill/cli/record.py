"""``compskill record TASK --demos N --seed S -o demos.h5 [--workers W] [--executor ray]``.

Records labelled demonstrations of a task with its simulated mentor and writes them to an HDF5
file (:mod:`compskill.data.demos`), then prints a per-style summary table. The demonstrations
run on a local process pool (default) or as Ray tasks (``--executor ray``, on a local Ray
instance or on the cluster given by ``--address``); the file does not depend on where they ran.
TASK is a task name or ``module:attr`` (:func:`compskill.learning.tasks.get_task`); its
:attr:`~compskill.learning.tasks.TaskSpec.record` names the mentor's ``record_demos(n_demos,
seed, *, workers, progress, env_kwargs) -> DemoSet``.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from compskill.cli._executor import add_executor_args, executor_from_args, positive_int
from compskill.cli._paths import missing_folders, output_problem
from compskill.data import DemoSet
from compskill.data.demos import MAX_DEMOS
from compskill.parallel import use_executor

__all__ = ["load_recorder", "register", "run"]


class TaskUnavailableError(RuntimeError):
    """The task's mentor module or function cannot be imported."""


def load_recorder(task: str) -> Callable[..., DemoSet]:
    """Return the ``record_demos`` function of ``task`` (its :attr:`TaskSpec.record`).

    Parameters
    ----------
    task : str
        A task name or ``"module:attr"`` (:func:`compskill.learning.tasks.get_task`).

    Raises
    ------
    ValueError
        If there is no such task.
    TaskUnavailableError
        If the task names no mentor, or its mentor module or function does not import.
    """
    from compskill.learning.tasks import get_task

    spec = get_task(task)
    try:
        func = spec.hook("record")
    except (ValueError, ImportError) as exc:
        raise TaskUnavailableError(f"task {task!r} is not available: {exc}") from exc
    if func is None:
        raise TaskUnavailableError(
            f"task {task!r} has no mentor to record with (TaskSpec.record is empty; "
            "expected 'module:function')"
        )
    return func


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def register(subparsers: Any) -> None:
    """Add the ``record`` command to ``subparsers``."""
    p = subparsers.add_parser(
        "record",
        help="record labelled demonstrations with a simulated mentor",
        description=__doc__.split("\n\n")[1] if __doc__ else None,
    )
    from compskill.learning.tasks import task_names

    p.add_argument(
        "task",
        metavar="TASK",
        nargs="?",
        help=f"task name ({', '.join(task_names())}) or module:attr of a TaskSpec",
    )
    p.add_argument("--task", dest="task_option", metavar="TASK", help="the same as TASK")
    p.add_argument("--demos", "-n", type=positive_int, required=True, help="number of demos")
    p.add_argument("--seed", "-s", type=_seed, required=True, help="experiment seed (>= 0)")
    p.add_argument("--output", "-o", type=Path, required=True, help="HDF5 file to write")
    add_executor_args(p, workers_help="demonstrations recorded at once (default: every core)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument(
        "--exact",
        action="store_true",
        help="record exactly --demos demonstrations (by default more are recorded, up to "
        f"{EXTEND_AT_MOST}x, while the set lacks a success or a failure: the critic needs both)",
    )
    p.set_defaults(func=run)


#: Without ``--exact``, a set that lacks a success or a failure is recorded again with twice as
#: many demonstrations, up to this many times ``--demos``.
EXTEND_AT_MOST = 4


def _lacks(demos: DemoSet) -> str | None:
    """Which label the set has none of (``"failed"``, ``"successful"``), or None."""
    n_ok = len(demos.successes)
    if n_ok == len(demos):
        return "failed"
    if n_ok == 0:
        return "successful"
    return None


def run(args: argparse.Namespace) -> int:
    """Record, save and summarise; return the exit status (0 ok, 2 bad input, 1 a task or
    backend that is not available).

    Bad input includes an output that cannot be written: an existing file without
    ``--force``, a folder, a path through a file or into a folder this user may not write in
    (all refused before recording), and a save that fails (an ``OSError``: nothing is left,
    neither the file nor the folders made for it)."""
    from compskill.data.recording import format_summary, summarize

    out: Path = args.output
    task = args.task if args.task_option is None else args.task_option
    if task is None or (args.task is not None and args.task_option not in (None, args.task)):
        print("error: TASK: give the task once (TASK or --task)", file=sys.stderr)
        return 2
    if out.exists() and out.is_dir():
        print(f"error: --output: {out} is a directory", file=sys.stderr)
        return 2
    if out.exists() and not args.force:
        print(f"error: --output: {out} exists (use --force to overwrite)", file=sys.stderr)
        return 2
    problem = output_problem(out)
    if problem is not None:  # found before the demonstrations are recorded, not after
        print(f"error: --output: {problem}", file=sys.stderr)
        return 2
    try:
        record = load_recorder(task)
    except (ValueError, TypeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except TaskUnavailableError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    try:
        executor = executor_from_args(args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:
        print(f"error: --executor: {exc}", file=sys.stderr)
        return 1
    if args.demos > MAX_DEMOS:  # before recording: the file could not be written
        print(
            f"error: --demos: a demonstration file holds at most {MAX_DEMOS} (MAX_DEMOS), "
            f"got {args.demos}",
            file=sys.stderr,
        )
        return 2
    start = time.perf_counter()
    # The recorder's batches go to ``executor`` (its worker count included).
    n = args.demos
    with executor, use_executor(executor):
        demos = record(n, args.seed, workers=None, progress=not args.no_progress)
        # the seeds of a set are a prefix of a larger one's: a larger set keeps these
        while not args.exact and _lacks(demos) and n < min(EXTEND_AT_MOST * args.demos, MAX_DEMOS):
            missing = _lacks(demos)
            n = min(2 * n, EXTEND_AT_MOST * args.demos, MAX_DEMOS)
            print(
                f"note: no {missing} demonstration among {len(demos)}; the critic needs both "
                f"(compskill learn refuses a set without): recording {n} (--exact: as asked)",
                file=sys.stderr,
            )
            demos = record(n, args.seed, workers=None, progress=not args.no_progress)
    elapsed = time.perf_counter() - start
    new_folders = missing_folders(out)
    try:
        demos.save(out)
    except OSError as exc:  # a full disk, a folder that refuses the write after all
        for folder in new_folders:  # the file is not written (atomic); nor are its folders
            with contextlib.suppress(OSError):
                folder.rmdir()
        print(
            f"error: --output: cannot write {out}: {exc.strerror or exc} (the "
            f"{len(demos)} demonstrations recorded are not saved)",
            file=sys.stderr,
        )
        return 2
    print(format_summary(summarize(demos)))
    print(f"\n{len(demos)} demonstrations of {task!r} in {elapsed:.1f} s -> {out}")
    missing = _lacks(demos)
    if missing:
        print(
            f"warning: no {missing} demonstration among {len(demos)}: compskill learn needs "
            "both for the critic; record more (--demos) or with another --seed",
            file=sys.stderr,
        )
    return 0
