"""A task's main job over several demonstration seeds: one run's figure is one draw.

Runs ``compskill demo --task TASK`` once per ``--seeds`` value, each recording its own
demonstrations with the simulated mentor, learning and evaluating on 100 seeds that learning
never used (``evaluation_seeds(seed + 1, 100)``), and prints each run's success rates beside
the mean, the smallest and the spread. The default task is the nunchaku (``--vision``: on the
robot's camera, with the mentor relabelling the robot's catches unless ``--no-relabel``, else
the paper's senses; issue 16's target: every seed >= 0.85, mean >= 0.90);
``--task ball_in_cup`` runs the plug-in of ``examples/ball_in_cup`` (its target: >= 0.90).

    python benchmarks/bench_demo_seeds.py [--task nunchaku] [--seeds 2027 2028 2029] \\
        [--vision [--no-relabel]] [--out runs/bench_demo_seeds] [--json OUT] [--quick]

Each run writes its whole folder under ``--out`` (``seed<N>/``: report, plots, the skill); the
videos are left out (``--no-video``), and for the nunchaku the changed nunchakus and the skill
file's forms (``--robust 0 --forms-trials 0``): the main job itself measures those. ``--quick``:
6 demonstrations, 8 practice trials, 4 evaluation seeds; its figures mean nothing.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from _common import make_parser, print_table, write_json


def run_seed(
    seed: int,
    out: Path,
    *,
    task: str,
    vision: bool,
    quick: bool,
    workers: int | None,
    relabel: bool = False,
) -> dict:
    """One main job; its summary's figures."""
    from compskill.cli import main as cli

    argv = ["demo", "--task", task, "--seed", str(seed), "--out", str(out), "--force"]
    argv += ["--no-video"]
    nunchaku = task == "nunchaku"
    if nunchaku:
        argv += ["--robust", "0", "--forms-trials", "0"]
        argv += ["--vision"] if vision else ["--no-vision"]
        argv += ["--relabel"] if relabel else ["--no-relabel"]
    if quick:
        argv += ["--demos", "6", "--max-trials", "8", "--trials", "4"]
        argv += ["--mentor-trials", "4"] if nunchaku else []
    if workers is not None:
        argv += ["--workers", str(workers)]
    t0 = time.perf_counter()
    code = cli(argv)
    if code != 0:
        raise SystemExit(f"compskill demo --seed {seed}: exit {code}")
    summary = json.loads((out / "summary.json").read_text())
    return {
        "seed": seed,
        "eval_success_rate": summary["eval_success_rate"],
        "lfd_only_success_rate": summary["lfd_only_success_rate"],
        "replay_success_rate": summary["replay_success_rate"],
        "practice_trials": summary.get("trials"),
        "learned": summary.get("learned"),
        "practice_caught": summary.get("success_rate_final"),
        "demo_weight_by_style": summary.get("demo_weight_by_style"),
        "mentor_relabelled_trials": summary.get("mentor_relabelled_trials"),
        "wall_s": time.perf_counter() - t0,
    }


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--task", default="nunchaku", help="the task's main job (default nunchaku)")
    parser.add_argument(
        "--seeds",
        type=int,
        nargs="+",
        default=None,
        help="demonstration seeds (default: 2027 2028 2029 for the nunchaku, else 0 1 2)",
    )
    parser.add_argument(
        "--vision", action="store_true", help="the nunchaku job on the robot's camera"
    )
    parser.add_argument(
        "--relabel",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="with --vision: the mentor relabels the robot's catches in the trials it grades "
        "(default: on, as compskill demo --vision)",
    )
    parser.add_argument("--out", type=Path, default=Path("runs/bench_demo_seeds"))
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    if args.seeds is None:
        args.seeds = [2027, 2028, 2029] if args.task == "nunchaku" else [0, 1, 2]
    if len(set(args.seeds)) != len(args.seeds) or any(s < 0 for s in args.seeds):
        parser.error(f"--seeds: expected distinct seeds >= 0, got {args.seeds}")
    if args.vision and args.task != "nunchaku":
        parser.error("--vision: the nunchaku's camera job only")
    if args.relabel is not None and not args.vision:
        parser.error("--relabel/--no-relabel: the nunchaku's camera job only (with --vision)")
    args.relabel = bool(args.vision and args.relabel is not False)
    records = [
        run_seed(
            s,
            args.out / f"seed{s}",
            task=args.task,
            vision=args.vision,
            quick=args.quick,
            workers=args.workers,
            relabel=args.relabel,
        )
        for s in args.seeds
    ]
    rates = np.array([r["eval_success_rate"] for r in records])
    stats = {
        "mean": float(rates.mean()),
        "min": float(rates.min()),
        "max": float(rates.max()),
        "std": float(rates.std(ddof=1)) if len(rates) > 1 else 0.0,
    }
    senses = f" ({'camera' if args.vision else 'touch and wrist load'}"
    senses += ", the mentor relabelling the catches)" if args.relabel else ")"
    print_table(
        records,
        [
            "seed",
            "eval_success_rate",
            "lfd_only_success_rate",
            "replay_success_rate",
            "practice_trials",
            "wall_s",
        ],
        title=f"{args.task} main job{senses if args.task == 'nunchaku' else ''} "
        "by demonstration seed, 100 unseen evaluation seeds each",
    )
    target = "each >= 0.85, mean >= 0.90" if args.task == "nunchaku" else "each >= 0.90"
    print(
        f"mean {stats['mean']:.2f}, min {stats['min']:.2f}, max {stats['max']:.2f}, "
        f"std {stats['std']:.2f} over {len(rates)} seeds; target: {target}"
    )
    if args.json:
        write_json(
            args.json,
            records,
            task=args.task,
            seeds=args.seeds,
            eval_success_rate=rates.tolist(),
            vision=args.vision,
            relabel=args.relabel,
            quick=args.quick,
            **stats,
        )


if __name__ == "__main__":
    main()
