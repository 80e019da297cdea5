"""What practice gains over learning from demonstrations alone, over several demonstration sets.

For each ``--demo-seeds`` value the new user's path of the README runs through the CLI:
``compskill record TASK --demos N --seed S``, ``compskill learn`` (the task's skill file, the
learner's defaults or ``--config YAML``, each practice seed of ``--seeds``) and ``compskill run RUN
--trials 100 --seed 987`` (100 seeds practice never used, the learned skill beside the
LfD-only one). It prints, per set, LfD only, the learned skill, the gain, and the trials
practice took to reach its stop rule, then the mean gain and its spread.

    python benchmarks/bench_practice.py [--task pendulum] [--demo-seeds 11 12 13 14 15] \\
        [--demos 20] [--seeds 0] [--config YAML] [--label NAME] [--out runs/bench_practice] \\
        [--json OUT]

JSON: one record per set and practice seed (``--seeds``: the experiment seed of ``compskill
learn``, which also draws the GP's subsets, so the LfD-only skill may differ by seed too) with
the keys ``task``, ``demo_seed``, ``practice_seed``, ``lfd_only``, ``learned``
(success rates over the evaluation seeds), ``gain``, ``trials_to_target`` (None when the
stop rule was not met) and ``practice_trials``; beside them ``mean_gain``, ``std_gain``,
``min_gain`` and the settings. Issue 19's targets (pendulum, sets 11-15 of 20): each learned
skill >= 0.90, no set worse than LfD only by more than 0.02. ``--quick``: 6 demonstrations, 8
trials, 10 evaluation seeds; its figures mean nothing.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from _common import make_parser, print_table, write_json


def run_set(task: str, seed: int, practice_seed: int, args, out: Path) -> dict:
    """Record, learn (practice seed ``practice_seed``) and evaluate one demonstration set; its
    figures."""
    from compskill.cli import main as cli
    from compskill.learning.run import resolve_task

    out.mkdir(parents=True, exist_ok=True)
    demos = out / f"demos{seed}.h5"
    n_demos, max_trials, trials = (6, 8, 10) if args.quick else (args.demos, None, 100)
    t0 = time.perf_counter()
    argv = ["record", task, "--demos", str(n_demos), "--seed", str(seed), "-o", str(demos)]
    code = cli([*argv, "--force"])  # (the same set again for another practice seed)
    if code != 0:
        raise SystemExit(f"compskill record {task} --seed {seed}: exit {code}")
    spec = resolve_task(task)
    run = out / (f"run{seed}" if practice_seed == 0 else f"run{seed}_p{practice_seed}")
    argv = ["learn", spec.skill, str(demos), "--env", task, "-o", str(run), "--force"]
    argv += ["--seed", str(practice_seed), "--no-progress"]
    if args.config:
        argv += ["--config", str(args.config)]
    if max_trials is not None:
        argv += ["--max-trials", str(max_trials)]
    if cli(argv) != 0:
        raise SystemExit(f"compskill learn (demonstration seed {seed}) failed")
    if cli(["run", str(run), "--trials", str(trials), "--seed", "987", "--no-progress"]) != 0:
        raise SystemExit(f"compskill run (demonstration seed {seed}) failed")
    summary = json.loads((run / "summary.json").read_text())
    lfd, learned = summary["lfd_only_success_rate"], summary["eval_success_rate"]
    return {
        "task": task,
        "demo_seed": seed,
        "practice_seed": practice_seed,
        "lfd_only": lfd,
        "learned": learned,
        "gain": learned - lfd,
        "trials_to_target": summary["trials"] if summary["learned"] else None,
        "practice_trials": summary["trials"],
        "wall_s": time.perf_counter() - t0,
    }


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--task", default="pendulum", help="a task with a recording mentor")
    parser.add_argument("--demo-seeds", type=int, nargs="+", default=[11, 12, 13, 14, 15])
    parser.add_argument("--demos", type=int, default=20, help="demonstrations per set")
    parser.add_argument(
        "--seeds",
        "--seed",
        dest="seeds",
        type=int,
        nargs="+",
        default=[0],
        help="the practice (experiment) seeds: each set is learned once per seed",
    )
    parser.add_argument("--config", type=Path, default=None, help="learner settings (YAML)")
    parser.add_argument("--label", default="defaults", help="a name for the settings")
    parser.add_argument("--out", type=Path, default=Path("runs/bench_practice"))
    args = parser.parse_args()
    if len(set(args.demo_seeds)) != len(args.demo_seeds) or min(args.demo_seeds) < 0:
        parser.error(f"--demo-seeds: expected distinct seeds >= 0, got {args.demo_seeds}")
    if args.demos < 2:
        parser.error(f"--demos: expected at least 2, got {args.demos}")
    if args.config is not None and not args.config.is_file():
        parser.error(f"--config: no such file: {args.config}")
    if len(set(args.seeds)) != len(args.seeds) or min(args.seeds) < 0:
        parser.error(f"--seeds: expected distinct seeds >= 0, got {args.seeds}")
    records = [
        run_set(args.task, s, p, args, args.out / args.label)
        for p in args.seeds
        for s in args.demo_seeds
    ]
    gains = np.array([r["gain"] for r in records])
    learned = np.array([r["learned"] for r in records])
    stats = {
        "mean_gain": float(gains.mean()),
        "std_gain": float(gains.std(ddof=1)) if len(gains) > 1 else 0.0,
        "min_gain": float(gains.min()),
        "mean_learned": float(learned.mean()),
        "min_learned": float(learned.min()),
    }
    print_table(
        records,
        ["demo_seed", "practice_seed", "lfd_only", "learned", "gain", "trials_to_target"],
        title=f"practice on {args.task} ({args.label}): {10 if args.quick else 100} unseen "
        "seeds per set",
    )
    print(
        f"gain of practice: mean {stats['mean_gain']:+.2f}, std {stats['std_gain']:.2f}, "
        f"worst {stats['min_gain']:+.2f}; "
        f"learned: mean {stats['mean_learned']:.2f}, min {stats['min_learned']:.2f}"
    )
    if args.json:
        write_json(
            args.json,
            records,
            label=args.label,
            config=None if args.config is None else args.config.read_text(),
            demos=6 if args.quick else args.demos,
            practice_seeds=args.seeds,
            quick=args.quick,
            **stats,
        )


if __name__ == "__main__":
    main()
