"""``compskill demo``: a task's main job, end to end on embedded defaults.

``--task`` picks the task (default ``nunchaku``, the nunchaku flipping challenge); every known
task whose :attr:`~compskill.learning.tasks.TaskSpec.demo` names a main-job module can run
here (``pendulum``: the inverted-pendulum swing-up). Either way: record labelled
demonstrations with the simulated mentor, learn the skill (definition + demonstrations +
evaluation, the twelve steps), evaluate the learned skill and its baselines on seeds not used
in learning, write the report and print the results table, all in one run folder (default
``runs/demo``). A main-job module offers ``DEFAULTS`` (at least ``demos``, ``trials``,
``max_trials`` and ``seed``), ``add_arguments(group)`` for its own options (each defaulting to
None) and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from typing import Any

from compskill.cli._executor import add_executor_args, executor_from_args
from compskill.parallel import use_executor

__all__ = ["DEFAULT_TASK", "register", "run"]

#: The task ``compskill demo`` runs without ``--task``.
DEFAULT_TASK = "nunchaku"
#: The options every main job takes.
_COMMON = ("demos", "trials", "max_trials", "seed")


def _jobs() -> dict[str, Any]:
    """Task name -> main-job module, for the known tasks that have one."""
    from compskill.learning.tasks import get_task, task_names

    jobs = {}
    for name in task_names():
        try:
            module_name = get_task(name).demo
            if not module_name:
                continue
            module = importlib.import_module(module_name)
            missing = [k for k in _COMMON if k not in getattr(module, "DEFAULTS", {})]
            if missing or not callable(getattr(module, "run", None)):
                raise TypeError(
                    f"its main job {module_name} needs DEFAULTS with {list(_COMMON)} and run(args)"
                    + (f" (DEFAULTS lacks {missing})" if missing else "")
                )
        except Exception as exc:
            print(f"compskill demo: task {name!r} skipped: {exc}", file=sys.stderr)
            continue
        jobs[name] = module
    return jobs


def register(subparsers: Any) -> None:
    """Add the ``demo`` command, with an option group per task that has options of its own."""
    jobs = _jobs()
    p = subparsers.add_parser(
        "demo",
        help="a task's main job: record, learn, evaluate and report into one run folder "
        f"(default: the {DEFAULT_TASK} flip)",
    )

    def defaults(key: str) -> str:
        return ", ".join(f"{t} {m.DEFAULTS[key]}" for t, m in jobs.items())

    p.add_argument(
        "--task",
        choices=sorted(jobs),
        default=DEFAULT_TASK if DEFAULT_TASK in jobs else None,
        help=f"the task (default: {DEFAULT_TASK})",
    )
    p.add_argument("--out", type=Path, default=Path("runs/demo"), help="run folder")
    p.add_argument(
        "--force", action="store_true", help="replace a run already in --out (removed whole)"
    )
    p.add_argument(
        "--demos", type=int, default=None, help=f"demonstrations to record ({defaults('demos')})"
    )
    p.add_argument(
        "--max-trials",
        type=int,
        default=None,
        help=f"practice trial budget ({defaults('max_trials')})",
    )
    p.add_argument("--trials", type=int, default=None, help="evaluation trials (default 100)")
    p.add_argument("--seed", type=int, default=None, help=f"experiment seed ({defaults('seed')})")
    add_executor_args(p, workers_help="jobs run at once (default: every core)")
    p.add_argument("--no-video", action="store_true", help="skip the videos")
    own: dict[str, tuple[str, ...]] = {}
    for name, module in jobs.items():
        before = {a.dest for a in p._actions}
        add = getattr(module, "add_arguments", None)
        if add is not None:
            try:
                add(p.add_argument_group(f"{name} only"))
            except argparse.ArgumentError as exc:  # an option another task already has
                print(f"compskill demo: task {name!r}: {exc}", file=sys.stderr)
        own[name] = tuple(a.dest for a in p._actions if a.dest not in before)
    p.set_defaults(func=run, _jobs=jobs, _own_options=own)


def run(args: argparse.Namespace) -> int:
    """Fill the task's defaults, refuse other tasks' options, run the task's main job."""
    if args.task is None:
        print("compskill demo: --task: no known task has a main job", file=sys.stderr)
        return 2
    module = args._jobs[args.task]
    foreign = {
        dest: task
        for task, dests in args._own_options.items()
        if task != args.task
        for dest in dests
        if dest not in args._own_options[args.task] and getattr(args, dest) is not None
    }
    if foreign:
        given = ", ".join(f"--{d.replace('_', '-')}" for d in sorted(foreign))
        owners = " / ".join(sorted(set(foreign.values())))
        print(
            f"compskill demo: {given}: {owners} only (not an option of --task {args.task})",
            file=sys.stderr,
        )
        return 2
    for name in (*_COMMON, *args._own_options[args.task]):
        if getattr(args, name) is None and name in module.DEFAULTS:
            setattr(args, name, module.DEFAULTS[name])
    from compskill.learning.run import check_run_folder

    try:
        check_run_folder(args.out, overwrite=args.force)  # before minutes of recording
        executor = executor_from_args(args)
    except (ValueError, TypeError, ImportError, FileExistsError) as exc:
        print(f"compskill demo: {exc}", file=sys.stderr)
        return 2
    try:
        with executor, use_executor(executor):
            return int(module.run(args) or 0)
    except (ValueError, FileNotFoundError) as exc:  # a damaged file of the run folder
        print(f"compskill demo: {exc}", file=sys.stderr)
        return 2
