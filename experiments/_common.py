"""Helpers shared by the nunchaku studies, so that no study imports another.

The table and JSON helpers are the benchmarks' (``benchmarks/_common.py``), imported from there:
every study prints :func:`print_table` and, given ``--json OUT``, writes :func:`write_json`
(the records with the machine and library versions).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root

from benchmarks._common import make_parser, print_table, write_json
from compskill.data import DemoSet, load_demos

__all__ = [
    "FRESH_STARTS_STREAM",
    "QUICK_BUDGET",
    "QUICK_DEMOS",
    "QUICK_MISTIMED",
    "demo_parser",
    "demo_plan",
    "load_or_record",
    "make_parser",
    "print_table",
    "swing_modes",
    "write_json",
]

#: The starts the studies of a learned camera skill's own trials run on
#: (``evaluation_seeds(FRESH_STARTS_STREAM, n)``): neither practice's seeds nor the main job's
#: evaluation seeds, and the same for every such study, so their figures are of the same starts.
FRESH_STARTS_STREAM = 8311
#: The mentor's search budget (candidates per post-trigger search) of a ``--quick`` run: fewer
#: candidates than the mentor's default (64-96), so recording is quicker and fails more often.
QUICK_BUDGET = 8
#: At most this many demonstrations in a ``--quick`` run.
QUICK_DEMOS = 6
#: Release shifts (ms) of the mentor's mistimed attempts that a ``--quick`` run adds where the
#: critic needs a failed demonstration (the mentor rarely fails one of six).
QUICK_MISTIMED = (-20, 20)


def demo_parser(description: str, *, demos: int, seed: int) -> argparse.ArgumentParser:
    """:func:`make_parser` (``--json``, ``--quick``) with the demonstrations' flags: ``--demos``,
    ``--seed``, ``--workers``, ``--demos-file`` and ``--mentor-budget``."""
    parser = make_parser(description)
    parser.add_argument("--demos", type=int, default=demos, help="demonstrations to record")
    parser.add_argument("--seed", type=int, default=seed, help="experiment seed")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--demos-file", help="load the demonstrations from / save them to HDF5")
    parser.add_argument(
        "--mentor-budget",
        type=int,
        default=None,
        help="candidates of each of the mentor's post-trigger searches (default: the "
        f"mentor's own; --quick: {QUICK_BUDGET})",
    )
    return parser


def load_or_record(
    args: argparse.Namespace, mistimed_ms: tuple[int, ...] = (), catch: str = "plan"
) -> tuple[DemoSet, float]:
    """The demonstrations of ``--demos-file`` if it exists, else ``--demos`` recorded with the
    simulated mentor (seed ``--seed``, ``--mentor-budget``; with ``--quick`` at most
    :data:`QUICK_DEMOS` and the budget :data:`QUICK_BUDGET`; and the mentor's attempts with the
    release moved by ``mistimed_ms``; caught as ``catch`` says, ``record_demos``'s; saved to
    ``--demos-file`` if given); and the seconds the recording took (nan when loaded)."""
    from compskill.tasks.nunchaku.mentor import record_demos

    budget = args.mentor_budget
    if args.quick:
        args.demos = min(args.demos, QUICK_DEMOS)
        budget = QUICK_BUDGET if budget is None else budget
    path = Path(args.demos_file) if args.demos_file else None
    if path is not None and path.exists():
        return load_demos(path), math.nan
    t0 = time.perf_counter()
    demos = record_demos(
        args.demos,
        args.seed,
        workers=args.workers,
        budget=budget,
        mistimed_ms=mistimed_ms,
        catch=catch,
    )
    took = time.perf_counter() - t0
    if path is not None:
        demos.save(path)
    return demos, took


def demo_plan(d) -> np.ndarray:
    """A demonstration's plan parameters (close delay in place of the close flip)."""
    return d.extras["plan_params"][int(d.metadata["trigger_step"])]


def swing_modes(bf: list, gap_ms: int = 150) -> list[list]:
    """Groups of demonstrations whose triggers lie close in time (presumably the same number of
    pumping strokes): sorted by trigger step, split where consecutive triggers are ``gap_ms``
    apart."""
    order = sorted(bf, key=lambda d: int(d.metadata["trigger_step"]))
    modes = [[order[0]]]
    for d in order[1:]:
        last = int(modes[-1][-1].metadata["trigger_step"])
        if int(d.metadata["trigger_step"]) - last > gap_ms:
            modes.append([])
        modes[-1].append(d)
    return modes
