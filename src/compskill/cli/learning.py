"""``compskill learn``, ``compskill run`` and ``compskill report``: the composite learning loop.

* ``compskill learn SKILL DEMOS --env ENV -o RUN``: steps 1-12 into a run folder;
* ``compskill run RUN --trials N --seed S``: evaluate the learned skill and its LfD-only
  baseline on seeds not used in learning, add the figures to ``RUN/summary.json``;
* ``compskill report RUN``: write the plots and print the summary table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from compskill.cli._executor import add_executor_args, executor_from_args
from compskill.learning.report import summary_rows, summary_table
from compskill.parallel import use_executor

__all__ = ["register", "summary_rows"]


def register(subparsers: Any) -> None:
    """Add ``learn``, ``run`` and ``report`` to ``subparsers``."""
    p = subparsers.add_parser(
        "learn",
        help="learn a skill from definition, demonstrations and evaluation (the twelve steps)",
    )
    p.add_argument("skill", metavar="SKILL", nargs="?", help="skill file or built-in skill name")
    p.add_argument("demos", metavar="DEMOS", type=Path, nargs="?", help="demonstration file (HDF5)")
    p.add_argument(
        "--task",
        "--env",
        dest="env",
        help="task: a name, module:attr of a TaskSpec, or an environment id",
    )
    p.add_argument("--output", "-o", type=Path, help="run folder (a new one)")
    p.add_argument(
        "--force", action="store_true", help="replace a run already in --output (removed whole)"
    )
    p.add_argument(
        "--resume",
        type=Path,
        metavar="RUN",
        default=None,
        help="continue the interrupted run in RUN from its latest checkpoint "
        "(SKILL, DEMOS, --env and the settings come from the run)",
    )
    p.add_argument(
        "--config",
        type=Path,
        metavar="YAML",
        default=None,
        help="learner settings in YAML, nested as the run's config.json holds them (e.g. "
        "'practice: {max_trials: 50}'); --max-trials, --batch-size and --seed override "
        "them; saved with the run",
    )
    p.add_argument("--max-trials", type=int, default=None, help="practice trial budget")
    p.add_argument("--batch-size", type=int, default=None, help="trials per parallel batch")
    p.add_argument("--seed", type=int, default=None, help="experiment seed (default 0)")
    add_executor_args(p, workers_help="trials run at once (default: every core)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_learn)

    r = subparsers.add_parser("run", help="evaluate a learned skill on fresh seeds")
    r.add_argument("run", metavar="RUN", type=Path, help="run folder")
    r.add_argument("--trials", type=int, default=100, help="evaluation trials")
    r.add_argument("--seed", type=int, default=1, help="evaluation seed")
    add_executor_args(r, workers_help="trials run at once (default: every core)")
    r.add_argument("--no-baseline", action="store_true", help="skip the LfD-only baseline")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=run_run)

    s = subparsers.add_parser(
        "report", help="plot a run (the generic plots and its task's own) and print its summary"
    )
    s.add_argument("run", metavar="RUN", type=Path, help="run folder")
    s.add_argument("--no-video", action="store_true", help="no videos from the task's hook")
    s.set_defaults(func=run_report)


def run_learn(args: argparse.Namespace) -> int:
    """``compskill learn``."""
    from tqdm import tqdm

    from compskill.cli.net import resolve_skill
    from compskill.learning.checkpoint import has_checkpoint
    from compskill.learning.config import LearnerConfig, load_config
    from compskill.learning.run import check_run_folder, learn_run, resolve_task, run_config

    try:
        if args.resume is not None:
            if not (args.resume / "config.json").exists():
                raise FileNotFoundError(
                    f"--resume: {args.resume} is not a run folder (no config.json)"
                )
            out, skill, demos, spec = args.resume, None, None, None
            config = LearnerConfig.from_saved(run_config(args.resume)["learner"])
            if not has_checkpoint(out):  # interrupted while learning from the demonstrations
                print(
                    f"compskill learn: {out} has no checkpoint yet: learning from the "
                    "demonstrations again, then practice from trial 0",
                    file=sys.stderr,
                )
        else:
            missing = [
                n
                for n, v in (
                    ("SKILL", args.skill),
                    ("DEMOS", args.demos),
                    ("--task", args.env),
                    ("--output", args.output),
                )
                if v is None
            ]
            if missing:
                raise ValueError(f"{', '.join(missing)} required (or --resume RUN)")
            out = args.output
            check_run_folder(out, overwrite=args.force)
            spec = resolve_task(args.env)
            skill = resolve_skill(args.skill)
            demos = args.demos
            if not demos.exists():
                raise FileNotFoundError(f"DEMOS: no such file {demos}")
            kw = {
                k: v
                for k, v in {
                    "max_trials": args.max_trials,
                    "batch_size": args.batch_size,
                    "seed": args.seed,
                }.items()
                if v is not None
            }
            base = load_config(args.config) if args.config is not None else None
            config = LearnerConfig.from_dict(kw, base=base)
    except (ValueError, TypeError, FileNotFoundError, FileExistsError) as exc:
        print(f"compskill learn: {exc}", file=sys.stderr)
        return 2
    bar = tqdm(
        total=config.practice.max_trials,
        desc="practice",
        unit="trial",
        disable=args.no_progress,
        file=sys.stderr,
    )
    ok = [0]

    def progress(rec: Any) -> None:
        ok[0] += rec.truth_success
        bar.n = rec.trial + 1
        bar.refresh()
        bar.set_postfix(graded_success=rec.graded_success)

    try:
        with executor_from_args(args) as ex, use_executor(ex):
            learner = learn_run(
                skill,
                demos,
                spec,
                out,
                config=config,
                progress=progress,
                resume=args.resume is not None,
                overwrite=args.force,
            )
    except (ValueError, TypeError, ImportError, FileNotFoundError, FileExistsError) as exc:
        bar.close()  # bad data, a damaged checkpoint: bad input, as bad arguments are
        print(f"compskill learn: {exc}", file=sys.stderr)
        return 2
    bar.close()
    print(summary_table(out))
    print(f"learned: {learner.learned()} after {len(learner.records)} trials -> {out}")
    return 0


def run_run(args: argparse.Namespace) -> int:
    """``compskill run``."""
    from tqdm import tqdm

    from compskill.learning.run import evaluate_run

    if not (args.run / "skill" / "learned.json").exists():
        print(
            f"compskill run: {args.run} is not a run folder (no skill/learned.json)",
            file=sys.stderr,
        )
        return 2
    if args.trials < 1:
        print(f"compskill run: --trials must be >= 1, got {args.trials}", file=sys.stderr)
        return 2
    n = args.trials * (1 if args.no_baseline else 2)
    bar = tqdm(total=n, desc="evaluation", unit="trial", disable=args.no_progress, file=sys.stderr)
    try:
        with executor_from_args(args) as ex, use_executor(ex):
            evaluate_run(
                args.run,
                args.trials,
                args.seed,
                baseline=not args.no_baseline,
                progress=lambda i, r: bar.update(1),
            )
    except (ValueError, TypeError, ImportError, FileNotFoundError) as exc:
        bar.close()
        print(f"compskill run: {exc}", file=sys.stderr)
        return 2
    bar.close()
    print(summary_table(args.run))
    return 0


def run_report(args: argparse.Namespace) -> int:
    """``compskill report``."""
    from compskill.learning.report import write_report

    if not (Path(args.run) / "skill" / "learned.json").is_file():
        print(
            f"compskill report: {args.run}: not a run folder (no skill/learned.json)",
            file=sys.stderr,
        )
        return 2
    try:
        # the run folder's files are read before any plot is written: a damaged one (the
        # summary included) leaves the folder as it was
        table = summary_table(args.run)
        paths = write_report(args.run, video=not args.no_video)
    except (FileNotFoundError, ValueError, ImportError) as exc:
        print(f"compskill report: {exc}", file=sys.stderr)
        return 2
    print(table)
    print("plots: " + ", ".join(str(p) for p in paths))
    return 0
