"""The main job on the inverted-pendulum swing-up (``compskill demo --task pendulum``).

Record labelled demonstrations with the simulated mentor, learn the skill (definition +
demonstrations + evaluation, the twelve steps), evaluate the learned skill and its LfD-only
skill on seeds not used in learning, write the plots and a video of a learned trial and of a
failure, and print the results table. Everything goes into one run folder.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

__all__ = ["DEFAULTS", "add_arguments", "run"]

# The evaluation target of the pendulum's main job is 95%, so its practice asks for 95% over
# the last 30 trials before it calls the skill learned (the library default is 90% over 20).
DEFAULTS = {"demos": 40, "trials": 100, "max_trials": 100, "seed": 0, "target": 0.95, "window": 30}


def add_arguments(group: Any) -> None:
    """The pendulum's main job has no options of its own."""


def run(args: argparse.Namespace) -> int:
    """Record, learn, evaluate, report; print the results table. Returns the exit status (2
    for options out of range).

    Raises
    ------
    ValueError
        If a file of the run folder is damaged while the job runs (``summary.json`` not a JSON
        object, for instance); the message names the file. ``compskill demo`` reports it and
        exits 2.
    """
    from tqdm import tqdm

    from compskill.learning.config import LearnerConfig, PracticeConfig
    from compskill.learning.report import summary_table, write_report
    from compskill.learning.run import evaluate_run, learn_run, prepare_run_folder
    from compskill.tasks.pendulum.mentor import record_demos
    from compskill.tasks.pendulum.spec import PENDULUM

    for name in ("demos", "trials"):
        if getattr(args, name) < 1:
            print(
                f"compskill demo: --{name} must be >= 1, got {getattr(args, name)}", file=sys.stderr
            )
            return 2
    if args.max_trials < 0 or args.seed < 0:
        print("compskill demo: --max-trials and --seed must be >= 0", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    out = prepare_run_folder(args.out, overwrite=args.force)
    print(f"[1/4] recording {args.demos} demonstrations of the pendulum swing-up")
    demos = record_demos(args.demos, args.seed, progress=True)
    demos.save(out / "demos.h5")
    print(
        f"      {len(demos.successes)}/{len(demos)} successful; styles: "
        + ", ".join(sorted({d.style for d in demos}))
    )

    print("[2/4] learning: demonstrations, then practice graded by the learned critic")
    config = LearnerConfig(
        practice=PracticeConfig(
            max_trials=args.max_trials, target=DEFAULTS["target"], window=DEFAULTS["window"]
        ),
        seed=args.seed,
    )
    bar = tqdm(total=args.max_trials, desc="practice", unit="trial", file=sys.stderr)

    def practice(rec: Any) -> None:
        bar.update(1)
        bar.set_postfix(graded_success=rec.graded_success)

    learner = learn_run(
        PENDULUM.skill,
        out / "demos.h5",
        "pendulum",
        out,
        config=config,
        progress=practice,
    )
    bar.close()
    print(f"      {len(learner.records)} practice trials, learned: {learner.learned()}")

    print(f"[3/4] evaluating on {args.trials} fresh seeds (learned skill and LfD-only)")
    bar = tqdm(total=2 * args.trials, desc="evaluation", unit="trial", file=sys.stderr)
    evaluate_run(out, args.trials, args.seed + 1, progress=lambda i, r: bar.update(1))
    bar.close()

    print("[4/4] report")
    paths = write_report(out, video=not args.no_video)
    from compskill._io import atomic_write_json, read_json

    summary = read_json(out / "summary.json", keys=("task",))  # a ValueError naming the file
    summary["demo_wall_s"] = time.perf_counter() - t0

    atomic_write_json(out / "summary.json", summary)
    print(summary_table(out))
    print("files: " + ", ".join(str(p.relative_to(out)) for p in paths))
    print(f"done in {summary['demo_wall_s']:.0f} s -> {out}")
    return 0
